"""``skisnow material stiffness | snowtest`` on the bundled synthetic examples; bad input exits 2."""
import json
from pathlib import Path

import numpy as np

from analysis.cases import KINDS, write_table
from analysis.material.synthetic import reference_EI
from skisnow.cli import main

DATA = Path(__file__).resolve().parents[2] / "data" / "material"


def test_stiffness_writes_a_ski_table_the_case_reader_accepts(tmp_path):
    out = tmp_path / "out"
    rc = main(["material", "stiffness", str(DATA / "bending.csv"), "--support-tail", "-0.75",
               "--support-shovel", "0.85", "--gauge-sigma", "1e-5", "--geometry", str(DATA / "geometry.csv"),
               "--torsion", str(DATA / "torsion_shovel.csv"), "--torsion-clamp", "0", "--torsion-at", "0.85",
               "--GJ", "60", "--output", str(out)])
    assert rc == 0
    ski = KINDS["ski_load"].data["ski"].read(out / "ski.csv")
    mid = (ski["x"] > -0.55) & (ski["x"] < 0.65)
    assert np.allclose(ski["EI"][mid], reference_EI(ski["x"][mid]), rtol=0.05)
    assert (out / "stiffness.png").stat().st_size > 10_000
    summary = json.loads((out / "stiffness.json").read_text())
    assert summary["sources"]["GJ"]["default"] > 0
    # a second run refuses to overwrite
    rc = main(["material", "stiffness", str(DATA / "bending.csv"), "--support-tail", "-0.75",
               "--support-shovel", "0.85", "--geometry", str(DATA / "geometry.csv"), "--GJ", "60",
               "--output", str(out)])
    assert rc == 2


def test_stiffness_bad_input_exits_2_with_a_message(tmp_path, capsys):
    rc = main(["material", "stiffness", str(DATA / "bending.csv"), "--support-tail", "-0.75",
               "--support-shovel", "1.2", "--geometry", str(DATA / "geometry.csv"), "--GJ", "60",
               "--output", str(tmp_path)])
    assert rc == 2
    assert "support_shovel = 1.2 m lies outside the ski" in capsys.readouterr().err
    same = write_table(tmp_path / "same.csv", {"x": np.linspace(-0.7, 0.8, 16), "F": np.full(16, 100.0),
                                               "h": np.zeros(16)})
    rc = main(["material", "stiffness", str(same), "--support-tail", "-0.75", "--support-shovel", "0.85",
               "--x-tail", "-0.85", "--x-shovel", "0.95", "--half-width", "0.035", "--thickness", "0.015",
               "--line-density", "0.9", "--GJ", "60", "--output", str(tmp_path / "o2")])
    assert rc == 2
    assert "same.csv, column 'F': all rows have the same F = 100" in capsys.readouterr().err


def test_snowtest_writes_the_law_json_and_the_shear_verdict(tmp_path):
    law = tmp_path / "law.json"
    rc = main(["material", "snowtest", "--penetration", str(DATA / "penetration.csv"), "--law-json", str(law),
               "--shear", str(DATA / "shear.csv"), "--output", str(tmp_path / "out")])
    assert rc == 0
    doc = json.loads(law.read_text())
    assert doc["law"] == "nonlinear" and doc["units"]["c1"] == "Pa/rad"
    assert abs(doc["c1"] / 0.45e6 - 1) < 0.15
    summary = json.loads((tmp_path / "out" / "snowtest.json").read_text())
    assert summary["shear"]["n"] == 79
    assert summary["shear"]["dependency"]["verdict"].startswith("no significant dependency")


def test_snowtest_zero_depth_is_named(tmp_path, capsys):
    pen = write_table(tmp_path / "pen.csv", {"F": [10.0, 20.0, 40.0, 80.0, 160.0, 320.0],
                                             "e": [0.001, 0.002, 0.0, 0.004, 0.005, 0.006],
                                             "edge_deg": [30.0] * 6, "H": [1e9] * 6, "L": [0.2] * 6})
    assert main(["material", "snowtest", "--penetration", str(pen), "--output", str(tmp_path / "o")]) == 2
    assert "pen.csv, line 4, column 'e': zero or negative penetration depth" in capsys.readouterr().err
    assert main(["material", "snowtest", "--output", str(tmp_path / "o")]) == 2
