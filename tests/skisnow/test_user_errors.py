"""The mistakes real users make, fed to the CLI: one line naming what is wrong and how to fix
it, exit code 2, no traceback, nothing created, and the check fires before any long work."""
import csv
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.cases import write_case
from skisnow.cli import main

ROOT = Path(__file__).parents[2]
POINTMASS = ROOT / "analysis" / "pointmass" / "data"
TRACK = ROOT / "analysis" / "track" / "data" / "turn_track_demo"
MATERIAL = ROOT / "tests" / "data" / "material"


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("skisnow: error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def scaled_csv(source: Path, target: Path, column: str, factor: float) -> None:
    """Copy a CSV with one column multiplied by ``factor`` (a unit mistake)."""
    lines = source.read_text().splitlines()
    out, header = [], None
    for row in csv.reader(lines):
        if not row or row[0].startswith("#"):
            out.append(",".join(row))
            continue
        if header is None:
            header = row
            out.append(",".join(row))
            continue
        j = header.index(column)
        row[j] = repr(float(row[j]) * factor)
        out.append(",".join(row))
    target.write_text("\n".join(out) + "\n")


def copy_case(source: Path, tmp_path: Path) -> Path:
    folder = tmp_path / source.name
    shutil.copytree(source, folder)
    return folder


@pytest.fixture
def no_solve(monkeypatch):
    """Any long computation reached is a failure: the checks must fire before it."""
    def boom(*args, **kwargs):
        raise AssertionError("the long computation started before the input was checked")
    monkeypatch.setattr("exudyn_models.turn.CarvedTurnSolver.solve", boom)
    monkeypatch.setattr("analysis.diagnosis.engine.evaluate_model", boom)
    return boom


# -- unit mistakes in case data --------------------------------------------------------------------

def test_times_in_milliseconds(tmp_path, capsys):
    case = copy_case(POINTMASS / "straight_run_synthetic", tmp_path)
    scaled_csv(POINTMASS / "straight_run_synthetic" / "times.csv", case / "times.csv", "t", 1e3)
    assert main(["friction", "fit", str(case), "--no-plot"]) == 2
    line = one_line_error(capsys)
    assert "times.csv" in line and "column 't'" in line and "milliseconds: give seconds" in line


def test_mass_in_grams(tmp_path, capsys, no_solve):
    case = copy_case(POINTMASS / "traverse_synthetic", tmp_path)
    toml = case / "case.toml"
    text = toml.read_text()
    mass = next(line for line in text.splitlines() if line.startswith("mass"))
    grams = float(mass.split("=")[1]) * 1e3
    toml.write_text(text.replace(mass, f"mass = {grams}"))
    assert main(["diagnose", str(case), "--quiet"]) == 2
    line = one_line_error(capsys)
    assert "[known] mass" in line and "grams: give kilograms" in line
    assert "--no-unit-checks" in line
    # data that are extreme on purpose: read as they are, and the work starts
    with pytest.raises(AssertionError, match="long computation started"):
        main(["diagnose", str(case), "--quiet", "--no-unit-checks"])


def test_radian_edge_angles_in_a_track_case(tmp_path, capsys, no_solve):
    case = copy_case(TRACK, tmp_path)
    scaled_csv(TRACK / "runs.csv", case / "runs.csv", "edge_deg", math.pi / 180)
    assert main(["diagnose", str(case), "--quiet"]) == 2
    line = one_line_error(capsys)
    assert "runs.csv" in line and "look like radians; give degrees" in line


def _ski_load_case(folder: Path, *, e_factor=1.0, load_factor=1.0) -> Path:
    xs = [-0.8 + 0.2 * i for i in range(10)]
    ski = {"x": xs, "half_width": [0.035] * 10, "thickness": [0.015] * 10, "camber": [0.0] * 10,
           "EI": [150.0] * 10, "GJ": [120.0] * 10, "line_density": [1.2] * 10}
    loads = {"load": [1, 2], "Fz": [300.0 * load_factor, 600.0 * load_factor], "Mx": [0.0, 0.0], "My": [0.0, 0.0]}
    pen = {"load": [1] * 5 + [2] * 5, "x": [-0.6, -0.2, 0.0, 0.2, 0.6] * 2,
           "e": [e_factor * v for v in (0.002, 0.003, 0.003, 0.003, 0.002, 0.004, 0.006, 0.006, 0.006, 0.004)]}
    return write_case(folder, "ski_load", {"ski": ski, "loads": loads, "penetration": pen},
                      known={"edge_deg": 15.0}, noise={"sigma_e": 1e-4})


@pytest.mark.parametrize("kind, words", [("e", ("penetration.csv", "column 'e'", "millimetres: give metres")),
                                         ("Fz", ("loads.csv", "column 'Fz'", "kilonewtons: give newtons"))])
def test_ski_load_in_millimetres_or_kilonewtons(tmp_path, capsys, no_solve, kind, words):
    folder = _ski_load_case(tmp_path / "c", e_factor=1e3 if kind == "e" else 1.0,
                            load_factor=1e-3 if kind == "Fz" else 1.0)
    assert main(["diagnose", str(folder), "--quiet"]) == 2
    line = one_line_error(capsys)
    assert all(w in line for w in words), line


def test_deflections_in_millimetres(tmp_path, capsys):
    bending = tmp_path / "bending_mm.csv"
    scaled_csv(MATERIAL / "bending.csv", bending, "h", 1e3)
    out = tmp_path / "out"
    assert main(["material", "stiffness", str(bending), "--support-tail", "-0.75", "--support-shovel", "0.85",
                 "--x-tail", "-0.8", "--x-shovel", "0.9", "--half-width", "0.035", "--thickness", "0.015",
                 "--line-density", "1.0", "--output", str(out)]) == 2
    line = one_line_error(capsys)
    assert "bending_mm.csv" in line and "column 'h'" in line and "millimetres: give metres" in line
    assert not out.exists()


@pytest.mark.parametrize("option, name", [("--penetration", "penetration.csv"), ("--shear", "shear.csv")])
def test_radian_edge_angles_in_a_snow_test(tmp_path, capsys, option, name):
    data = tmp_path / name
    scaled_csv(MATERIAL / name, data, "edge_deg", math.pi / 180)
    out = tmp_path / "out"
    assert main(["material", "snowtest", option, str(data), "--output", str(out)]) == 2
    line = one_line_error(capsys)
    assert name in line and "column 'edge_deg'" in line and "radians; give degrees" in line
    assert not out.exists()


def test_track_coordinates_in_millimetres(tmp_path, capsys, no_solve):
    case = copy_case(TRACK, tmp_path)
    scaled_csv(TRACK / "tracks.csv", case / "mm.csv", "x", 1e3)
    scaled_csv(case / "mm.csv", case / "tracks.csv", "y", 1e3)
    assert main(["diagnose", str(case), "--quiet"]) == 2
    line = one_line_error(capsys)
    assert "tracks.csv" in line and ("column 'x'" in line or "column 'y'" in line), line
    assert "extent of a run's track" in line and "millimetres: give metres" in line


def test_declared_noise_far_below_the_misfit_names_the_column(tmp_path, capsys):
    case = copy_case(POINTMASS / "straight_run_synthetic", tmp_path)
    toml = case / "case.toml"
    toml.write_text(toml.read_text().replace("sigma_t = 0.0001", "sigma_t = 1e-7"))
    assert main(["friction", "fit", str(case), "--no-plot"]) == 0
    err = capsys.readouterr().err
    warning = [line for line in err.splitlines() if line.startswith("skisnow: warning:")]
    assert len(warning) == 1 and "column t of the times table" in warning[0] and "sigma_t" in warning[0]


# -- names ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("option, value, words", [("--start", "muu=0.02", "did you mean 'mu'"),
                                                  ("--profile", "cdaa", "did you mean 'cda'")])
def test_unknown_parameter_names_are_errors(capsys, option, value, words):
    assert main(["friction", "fit", str(POINTMASS / "straight_run_synthetic"), option, value, "--no-plot"]) == 2
    line = one_line_error(capsys)
    assert f"{option} {value.split('=')[0]}" in line and words in line


def test_unknown_control_point_in_exclude(capsys):
    case = ROOT / "analysis" / "dlt" / "data" / "demo"
    assert main(["dlt", "calibrate", str(case), "--exclude", "G9999", "--no-plots"]) == 2
    assert "--exclude G9999: the case has no point 'G9999'" in one_line_error(capsys)


def test_unknown_camera_in_cameras(capsys):
    case = ROOT / "analysis" / "dlt" / "data" / "demo"
    assert main(["dlt", "calibrate", str(case), "--cameras", "cam1,cam3", "--no-plots"]) == 2
    line = one_line_error(capsys)
    assert "camera cam3 asked for is not in the recording" in line and "its cameras: cam1, cam2" in line


# -- files and folders ------------------------------------------------------------------------------

MOTION = ROOT / "tests" / "data" / "motion"


@pytest.mark.parametrize("command, data, extra", [
    ("skid", "ski_points.csv", ["--slope-deg", "16"]),
    ("knee", "landmarks.csv", ["--anthropometry", str(MOTION / "anthropometry.csv")]),
])
def test_motion_bad_input_leaves_no_output_folder(tmp_path, capsys, command, data, extra):
    """A malformed input (text in a coordinate column) is an error before the output folder exists."""
    bad = tmp_path / data
    rows = [line for line in (MOTION / data).read_text().splitlines() if not line.startswith("#")]
    rows[1] = ",".join(rows[1].split(",")[:-1] + ["oops"])   # the first data row's last coordinate
    bad.write_text("\n".join(rows) + "\n")
    out = tmp_path / "out"
    assert main(["motion", command, str(bad), *extra, "--output", str(out)]) == 2
    line = one_line_error(capsys)
    assert data in line and "line 2" in line and "oops" in line, line
    assert not out.exists()



def test_fmu_build_into_a_file_is_one_line_without_traceback(tmp_path):
    target = tmp_path / "a_file"
    target.write_text("mine\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-m", "skisnow", "fmu", "build", str(target)], capture_output=True,
                         text=True, env=env, timeout=120)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip() == f"skisnow: error: OUT_DIR {target} is a file, not a folder; give a folder name"
    assert target.read_text() == "mine\n"


def test_turn_output_that_is_a_file_is_caught_before_the_solve(tmp_path, capsys, no_solve):
    target = tmp_path / "figures"
    target.write_text("mine\n")
    assert main(["turn", "--output", str(target)]) == 2
    assert "is a file, not a folder" in one_line_error(capsys)
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder" / "pressure_map.png").write_text("mine\n")
    assert main(["turn", "--output", str(tmp_path / "folder")]) == 2
    assert "--overwrite" in one_line_error(capsys)


def test_no_parent_folder_is_made_up(tmp_path, capsys, no_solve):
    missing = tmp_path / "no" / "such" / "dir"
    assert main(["diagnose", str(POINTMASS / "straight_run_synthetic"), "--json", str(missing / "out.json"),
                 "--quiet"]) == 2
    line = one_line_error(capsys)
    assert str(missing) in line and "--parents" in line
    assert not (tmp_path / "no").exists()
    assert main(["turn", "--output", str(missing)]) == 2
    assert "--parents" in one_line_error(capsys) and not (tmp_path / "no").exists()


def test_parents_creates_the_folders_when_asked(tmp_path, capsys):
    target = tmp_path / "new" / "deeper" / "fit.json"
    assert main(["friction", "fit", str(POINTMASS / "straight_run_synthetic"), "--json", str(target),
                 "--no-plot", "--parents"]) == 0
    assert target.is_file()


def test_utf8_bom_in_case_toml_is_accepted(tmp_path, capsys):
    case = copy_case(POINTMASS / "straight_run_synthetic", tmp_path)
    toml = case / "case.toml"
    toml.write_bytes(b"\xef\xbb\xbf" + toml.read_bytes())
    from analysis.cases import load_case
    assert load_case(case).experiment == "straight_run"
    toml.write_bytes(toml.read_bytes().replace(b"SYNTHETIC", b"\xff\xfe"))
    assert main(["friction", "fit", str(case), "--no-plot"]) == 2
    assert "not a UTF-8 text file" in one_line_error(capsys)


def test_semicolon_separated_csv_gets_a_hint(tmp_path, capsys):
    case = copy_case(POINTMASS / "straight_run_synthetic", tmp_path)
    profile = case / "profile.csv"
    profile.write_text("\n".join(line.replace(",", ";") for line in profile.read_text().splitlines()) + "\n")
    assert main(["friction", "fit", str(case), "--no-plot"]) == 2
    line = one_line_error(capsys)
    assert "profile.csv" in line and "separated by semicolons: save it comma separated" in line


# -- options ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("args, words", [
    (["--speed", "0"], "--speed: the speed v must lie in (0, 70] m/s"),
    (["--speed", "120"], "120 km/h = 33.3 m/s"),
    (["--mass", "80000"], "in grams?"),
    (["--snow-k", "-6e6"], "k must be a positive number of N/m^3"),
    (["--snow-k=-6e6"], "got -6e+06"),
    (["--shear-limit", "-1.5E5"], "--shear-limit: the ultimate shear pressure must be a positive number of Pa"),
])
def test_turn_options_out_of_range(capsys, no_solve, args, words):
    assert main(["turn", "--no-plots", *args]) == 2
    assert words in one_line_error(capsys)


def test_negative_number_is_a_value_in_a_real_process():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-m", "skisnow", "turn", "--snow-k", "-6e6", "--no-plots"],
                         capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 2 and "expected one argument" not in run.stderr and "Traceback" not in run.stderr
    assert run.stderr.startswith("skisnow: error: --snow-k: the snow hardness k must be a positive number")


def test_reconstruct_with_a_calibration_table_prints_no_nan(tmp_path, capsys):
    case, out = tmp_path / "case", tmp_path / "cal"
    assert main(["dlt", "synth", str(case), "--frames", "8"]) == 0
    assert main(["dlt", "calibrate", str(case), "--out", str(out), "--no-plots"]) == 0
    capsys.readouterr()
    assert main(["dlt", "reconstruct", str(case), "--calibration", str(out / "calibration.csv"),
                 "--out", str(tmp_path / "rec"), "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "nan" not in text.lower()
    assert "control point residual RMS: not computed (the calibration was given as a table" in text


def test_sweep_default_plots_without_ski_radius_in_the_outputs(tmp_path):
    """The model's default plots of a sweep whose outputs leave out ski_radius (and
    penetration_depth), without a [[plots]] table: drawn, without Howe curves it cannot know."""
    from analysis.studies.plots import draw
    from exudyn_models.turn.study import CARVED_TURN, _howe_curves
    phi = [30.0 + 5 * i for i in range(8)]
    columns = {"phi_deg": phi, "r": [12.0 - 0.5 * i for i in range(8)], "ski": ["A"] * 8,
               "speed": [9.0] * 8, "max_pressure": [1e5] * 8, "snow_k": [6.25e6] * 8, "skid": [False] * 8}
    for desc in CARVED_TURN.plots:
        assert draw(desc, columns, tmp_path, references=CARVED_TURN.references).stat().st_size > 1000
    assert _howe_curves(columns) == []
    curves = _howe_curves({**columns, "ski_radius": [15.8] * 8})
    assert [label for _, _, label in curves] == ["Howe r_hard, R = 15.8 m"]


def test_ski_csv_in_millimetres_is_refused_before_the_solve(tmp_path, capsys, no_solve):
    from exudyn_models.ski import preset
    good = preset("A").to_csv(tmp_path / "ski_A.csv")
    bad = tmp_path / "ski_mm.csv"
    scaled_csv(good, bad, "half_width", 1e3)
    assert main(["turn", "--ski", str(bad), "--no-plots"]) == 2
    line = one_line_error(capsys)
    assert "ski_mm.csv" in line and "column 'half_width'" in line and "millimetres: give metres" in line


def test_ski_load_with_a_hopeless_base_misfit_stops_before_the_ranking(tmp_path, capsys, monkeypatch):
    """Penetrations in cm that pass the range check (all below 0.5): the base fit alone shows
    that no effect can explain them; the ranking (minutes) never starts."""
    from exudyn_models.ski_load.synthetic import DESIGNS, write_ski_load_case

    def no_ranking(*args, **kwargs):
        raise AssertionError("the ranking started although the base misfit is hopeless")
    monkeypatch.setattr("analysis.diagnosis.engine.rank_effects", no_ranking)
    good = tmp_path / "good"
    write_ski_load_case(good, design=DESIGNS["short_cycle"])
    case = copy_case(good, tmp_path / "cm")
    scaled_csv(good / "penetration.csv", case / "penetration.csv", "e", 60.0)
    assert main(["diagnose", str(case), "--quiet"]) == 2
    line = one_line_error(capsys)
    assert "column e of the penetration table is in m (not mm or cm" in line and "sigma_e" in line
    assert "no effect can repair it" in line
