"""skisnow/commands/fmu.py: ``skisnow fmu build`` and ``skisnow cosim``."""
import json
from pathlib import Path

from fmpy.validation import validate_fmu

from skisnow.cli import main


def test_fmu_build_writes_valid_fmus_and_keeps_foreign_files(tmp_path, capsys):
    out = tmp_path / "fmus"
    assert main(["fmu", "build", str(out), "--fmi", "2", "3"]) == 0
    names = sorted(p.name for p in out.glob("*.fmu"))
    assert names == ["SkisnowMassSpring.fmu", "SkisnowMassSpringFmi3.fmu", "SkisnowSki.fmu", "SkisnowSkiFmi3.fmu",
                     "SkisnowSkier.fmu", "SkisnowSkierFmi3.fmu", "SkisnowSledge.fmu", "SkisnowSledgeFmi3.fmu"]
    assert all(validate_fmu(str(out / n)) == [] for n in names)
    assert main(["fmu", "build", str(out), "--only", "skier"]) == 0          # ours: replaced
    foreign = tmp_path / "x"
    foreign.mkdir()
    (foreign / "SkisnowSkier.fmu").write_text("mine")
    assert main(["fmu", "build", str(foreign), "--only", "skier"]) == 2
    assert "not an FMU built by skisnow" in capsys.readouterr().err
    assert (foreign / "SkisnowSkier.fmu").read_text() == "mine"
    assert main(["fmu", "build", str(foreign), "--only", "boot"]) == 2
    assert "unknown FMU 'boot'" in capsys.readouterr().err


def test_cosim_runs_the_turn_and_writes_its_outputs(tmp_path, capsys):
    out = tmp_path / "cosim"
    assert main(["cosim", "--stop-time", "0.05", "--out", str(out), "--slope-deg", "15"]) == 0
    assert (out / "turn.png").stat().st_size > 10_000
    summary = json.loads((out / "cosim-summary.json").read_text())
    assert summary["interface"] == "stand-in" and summary["steps"] == 50
    assert summary["stop_reason"] == "reached the stop time" and summary["terminated_by"] == []
    header = (out / "turn.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "skier.binding_force" in header and "ski.position" in header
    assert "coupling defect" in capsys.readouterr().out
    assert main(["cosim", "--stop-time", "0.05", "--out", str(out)]) == 0     # our files: replaced


def test_cosim_bad_input(tmp_path, capsys):
    assert main(["cosim", "--step", "0", "--out", str(tmp_path / "a")]) == 2
    assert "--step must be a positive number" in capsys.readouterr().err
    assert main(["cosim", "--ski", str(tmp_path / "none.fmu"), "--out", str(tmp_path / "a")]) == 2
    assert "--ski: no such FMU file" in capsys.readouterr().err
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "turn.csv").write_text("user data")
    assert main(["cosim", "--out", str(tmp_path / "b")]) == 2
    assert "not written by 'skisnow cosim'" in capsys.readouterr().err
    assert (tmp_path / "b" / "turn.csv").read_text() == "user data"
    assert main(["cosim", "--leg", "ski", "--out", str(tmp_path / "c"), "--parents"]) == 2   # the stand-in
    assert "cannot evaluate the leg in its step" in capsys.readouterr().err


def test_cosim_that_fails_says_so_in_one_line_and_writes_nothing(tmp_path, capsys, monkeypatch):
    import fmu_wrappers.build
    import fmu_wrappers.turn
    from fmu_wrappers.master import MasterError

    def failing_turn(*args, **kwargs):
        raise MasterError("a slave could not take the step from t = 0.02 s with H = 7.81e-05 s")

    monkeypatch.setattr(fmu_wrappers.build, "build_fmu", lambda name, folder: Path(folder) / f"{name}.fmu")
    monkeypatch.setattr(fmu_wrappers.turn, "run_turn", failing_turn)
    out = tmp_path / "c"
    assert main(["cosim", "--step", "0.005", "--out", str(out), "--parents"]) == 1
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("skisnow: error")]
    assert len(err) == 1 and "co-simulation stopped" in err[0] and "t = 0.02 s" in err[0] and "--step" in err[0]
    assert "--acceleration iqn-ils" in err[0] and "--leg ski" in err[0]
    assert not out.exists() or not any(out.iterdir())


def test_fmu_check_names_what_a_host_needs_and_what_is_missing(tmp_path, capsys, monkeypatch):
    out = tmp_path / "fmus"
    assert main(["fmu", "build", str(out), "--only", "ski"]) == 0
    capsys.readouterr()
    fmu = str(out / "SkisnowSki.fmu")
    monkeypatch.delenv("SKISNOW_PYTHON_LIB", raising=False)
    monkeypatch.delenv("SKISNOW_PYTHON", raising=False)
    assert main(["fmu", "check", fmu]) == 0
    report = capsys.readouterr().out
    assert "needs: Python 3." in report and "numpy, scipy, exudyn" in report
    assert "MISSING" not in report and "can run SkisnowSki.fmu" in report
    monkeypatch.setenv("SKISNOW_PYTHON_LIB", str(tmp_path / "libpython3.so"))
    assert main(["fmu", "check", fmu]) == 2
    report = capsys.readouterr().out
    assert f"MISSING  Python library {tmp_path / 'libpython3.so'} (from SKISNOW_PYTHON_LIB) not found" in report
    assert "cannot run SkisnowSki.fmu here: missing the Python library" in report
    monkeypatch.delenv("SKISNOW_PYTHON_LIB")
    monkeypatch.setenv("SKISNOW_PYTHON", str(tmp_path / "python"))
    assert main(["fmu", "check", fmu]) == 2
    assert "set SKISNOW_PYTHON to the python executable" in capsys.readouterr().out
    (tmp_path / "notes.fmu").write_text("not a zip")
    assert main(["fmu", "check", str(tmp_path / "notes.fmu")]) == 2
    assert capsys.readouterr().err.strip() == f"skisnow: error: {tmp_path / 'notes.fmu'} is not an FMU (not a zip file)"
    assert main(["fmu", "check", str(tmp_path / "none.fmu")]) == 2
    assert "no such FMU file" in capsys.readouterr().err


def test_a_c_compiler_that_fails_is_one_line_with_the_way_out(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("CC", "false")                 # found on the PATH, fails without a message
    assert main(["fmu", "build", str(tmp_path / "a"), "--only", "mass_spring", "--fmi", "2"]) == 2
    errors = [ln for ln in capsys.readouterr().err.splitlines() if "error" in ln]      # beside the progress
    assert len(errors) == 1 and "compiling the FMU's C layer with" in errors[0] and "--no-c-layer" in errors[0]
    assert "Traceback" not in errors[0] and not (tmp_path / "a" / "SkisnowMassSpring.fmu").exists()


def test_fmu_build_without_a_c_compiler_says_how_to_go_on(tmp_path, capsys, monkeypatch):
    import fmu_wrappers.host_layer as host_layer
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(host_layer.shutil, "which", lambda name: None)
    assert main(["fmu", "build", str(tmp_path / "a"), "--only", "mass_spring"]) == 2
    err = capsys.readouterr().err
    assert "no C compiler found" in err and "--no-c-layer" in err and not (tmp_path / "a").exists()
    assert main(["fmu", "build", str(tmp_path / "b"), "--only", "mass_spring", "--no-c-layer"]) == 0
    capsys.readouterr()
    assert main(["fmu", "check", str(tmp_path / "b" / "SkisnowMassSpring.fmu")]) == 0
    report = capsys.readouterr().out
    assert "no C layer in this FMU" in report and "only a Python-based host can run it" in report
