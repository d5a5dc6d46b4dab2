"""``skisnow motion skid | knee`` on the bundled synthetic examples; bad input exits 2."""
import json
from pathlib import Path

import numpy as np

from analysis.cases import read_table, write_table
from skisnow.cli import main

DATA = Path(__file__).resolve().parents[2] / "data" / "motion"


def test_skid_reports_turns_with_inner_and_outer_ski(tmp_path):
    out = tmp_path / "out"
    assert main(["motion", "skid", str(DATA / "ski_points.csv"), "--slope-deg", "16", "--output", str(out)]) == 0
    doc = json.loads((out / "skid.json").read_text())
    complete = [t for t in doc["turns"] if t["complete"]]
    assert len(complete) == 2
    for t in complete:
        inner, outer = t["skis"][t["inner"]], t["skis"][t["outer"]]
        assert inner["peak_alpha_deg"] > outer["peak_alpha_deg"]        # 7 deg vs 2 deg in the example
        assert inner["mean_area_cm2_per_cm"] > outer["mean_area_cm2_per_cm"]
    turns = read_table(out / "skid_turns.csv", ("turn", "ski", "peak_alpha_deg"), types={"ski": "str"})
    assert len(turns) == 2 * len(doc["turns"])
    assert (out / "skid.png").exists()


def test_knee_from_landmarks_and_anthropometry(tmp_path):
    out = tmp_path / "out"
    assert main(["motion", "knee", str(DATA / "landmarks.csv"), "--anthropometry", str(DATA / "anthropometry.csv"),
                 "--output", str(out)]) == 0
    doc = json.loads((out / "knee.json").read_text())
    ext = doc["extremes"]
    assert ext["compression"] < -1000 and ext["extensor_moment"] < -200 and ext["shear_anterior"] > 500
    knee = read_table(out / "knee.csv", ("t", "shear", "compression", "moment"))
    assert len(knee) == 181 - 40


def test_knee_bad_anthropometry_names_the_segment(tmp_path, capsys):
    table = read_table(DATA / "anthropometry.csv", ("segment", "measure", "value"),
                       types={"segment": "str", "measure": "str"})
    value = table["value"].copy()
    value[(table["segment"] == "shank") & (table["measure"] == "length")] = 0.0
    bad = write_table(tmp_path / "anthro.csv", {"segment": table["segment"], "measure": table["measure"],
                                                "value": value})
    rc = main(["motion", "knee", str(DATA / "landmarks.csv"), "--anthropometry", str(bad), "--output", str(tmp_path)])
    assert rc == 2
    assert "segment 'shank' has zero length" in capsys.readouterr().err
