"""The report of skisnow dlt reconstruct: JSON keys of the issue, tables, figures."""
import json

import numpy as np

from analysis.dlt import rig
from analysis.dlt.observations import Observations
from analysis.dlt.plots import write_figures
from analysis.dlt.report import analyse


def test_json_has_the_promised_keys(tmp_path):
    rec = rig.make_recording(rig.grid_field(), n_frames=30, noise_px=0.5, check_ids=["G23"], seed=5)
    report = analyse(Observations.from_recording(rec), frame_rate=rec.fps)
    data = json.loads(report.write_json(tmp_path / "out.json").read_text())
    assert {"points", "check", "control_rms_px", "warnings"} <= set(data)
    assert {"frame", "id", "X", "Y", "Z"} <= set(data["points"][0])
    assert data["check"][0]["id"] == "G23" and data["check"][0]["error"] < 0.05
    assert isinstance(data["warnings"], list) and all(isinstance(w, str) for w in data["warnings"])
    assert abs(data["control_rms_px"] - report.calibration.control_rms_px) < 1e-12
    # check error = RMS 3-D distance over the frames where the checkpoint was reconstructed
    d = report.reconstruction.point("G23")
    ok = d["status"] == "ok"
    dist = np.linalg.norm(np.stack([d["X"][ok], d["Y"][ok], d["Z"][ok]], 1) - rec.point("G23"), axis=1)
    assert abs(data["check"][0]["error"] - np.sqrt(np.mean(dist ** 2))) < 1e-12
    assert data["check"][0]["n_frames"] == ok.sum()
    paths = report.write_tables(tmp_path / "tables") + write_figures(report, tmp_path / "fig")
    assert all(p.exists() and p.stat().st_size > 0 for p in paths)
    assert {p.name for p in paths} >= {"calibration.csv", "residuals.csv", "points.csv", "check.csv",
                                       "residuals.png", "check.png", "trajectories.png"}
