"""``skisnow friction fit``: output, JSON keys of issue 4, exit codes on bad input."""
import json
from pathlib import Path

from analysis.cases import write_case
from skisnow.cli import main

DATA = Path(__file__).parents[2] / "analysis" / "pointmass" / "data"


def test_fit_prints_intervals_writes_json_and_plot(tmp_path, capsys):
    out, png = tmp_path / "fit.json", tmp_path / "fit.png"
    code = main(["friction", "fit", str(DATA / "straight_run_synthetic"), "--json", str(out), "--plot", str(png)])
    assert code == 0
    text = capsys.readouterr().out
    assert "95 % interval" in text and "mu" in text and "cda" in text and "correlation" in text
    doc = json.loads(out.read_text())
    assert set(doc) == {"parameters", "rms", "identifiable", "correlation"}
    assert set(doc["parameters"]) == {"mu", "cda", "v0"}
    assert all(set(entry) == {"value", "ci95"} for entry in doc["parameters"].values())
    lo, hi = doc["parameters"]["cda"]["ci95"]
    assert lo < doc["parameters"]["cda"]["value"] < hi
    assert doc["identifiable"] == {"mu": True, "cda": True, "v0": True}
    assert abs(doc["correlation"]["mu"]["mu"] - 1.0) < 1e-12 and -1 <= doc["correlation"]["mu"]["cda"] <= 1
    assert png.stat().st_size > 10_000


def test_effect_option_on_the_traverse_lowers_the_error(tmp_path, capsys):
    base, better = tmp_path / "base.json", tmp_path / "better.json"
    case = str(DATA / "traverse_synthetic")
    assert main(["friction", "fit", case, "--json", str(base), "--no-plot"]) == 0
    assert main(["friction", "fit", case, "--effect", "reynolds_drag", "--json", str(better), "--no-plot"]) == 0
    a, b = json.loads(base.read_text()), json.loads(better.read_text())
    assert b["rms"] < a["rms"] and {"drag_drop", "v_crit"} <= set(b["parameters"])


def test_bad_input_exits_with_code_2(tmp_path, capsys):
    folder = write_case(tmp_path / "c", "straight_run",
                        {"profile": {"x": [0.0, 10.0, 20.0], "z": [5.0, 3.0, 0.0]},
                         "times": {"x": [5.0, 25.0], "t": [1.0, 2.0]}},
                        known={"mass": 80.0, "air_density": 1.0})
    assert main(["friction", "fit", str(folder), "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert "times.csv, line 3, column 'x'" in err and "outside the profile" in err
    assert main(["friction", "fit", str(DATA / "straight_run_synthetic"), "--effect", "wind", "--no-plot"]) == 2
    assert "unknown effect" in capsys.readouterr().err
    assert main(["friction", "fit", str(DATA / "straight_run_synthetic"), "--start", "mu:0.1", "--no-plot"]) == 2
    assert "NAME=VALUE" in capsys.readouterr().err
