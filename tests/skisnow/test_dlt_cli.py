"""skisnow dlt synth / calibrate / reconstruct from the command line."""
import json

from skisnow.cli import main


def test_synth_calibrate_reconstruct(tmp_path, capsys):
    case = tmp_path / "case"
    assert main(["dlt", "synth", str(case), "--frames", "25", "--noise", "0.5"]) == 0
    out = tmp_path / "out"
    assert main(["dlt", "calibrate", str(case), "--out", str(out), "--no-plots"]) == 0
    assert (out / "calibration.csv").exists() and (out / "residuals.csv").exists()
    js = tmp_path / "r.json"
    csv = tmp_path / "points.csv"
    assert main(["dlt", "reconstruct", str(case), "--json", str(js), "--csv", str(csv), "--out", str(out),
                 "--trajectory", "quintic", "--no-plots"]) == 0
    data = json.loads(js.read_text())
    assert {"points", "check", "control_rms_px", "warnings"} <= set(data)
    assert data["check"][0]["id"] == "G23" and csv.exists()
    # reconstruct with the calibration table written before
    js2 = tmp_path / "r2.json"
    assert main(["dlt", "reconstruct", str(case), "--json", str(js2), "--out", str(tmp_path / "o2"),
                 "--calibration", str(out / "calibration.csv"), "--no-plots"]) == 0
    d2 = json.loads(js2.read_text())
    assert abs(d2["check"][0]["error"] - data["check"][0]["error"]) < 1e-6


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["dlt", "reconstruct", str(tmp_path / "nothing"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("skisnow: error:") and "case.toml" in err
    case = tmp_path / "case"
    main(["dlt", "synth", str(case), "--frames", "12"])
    assert main(["dlt", "calibrate", str(case), "--dlt-lam", "1", "--no-plots", "--out", str(tmp_path / "o")]) == 2
    assert "--smooth-dlt" in capsys.readouterr().err
