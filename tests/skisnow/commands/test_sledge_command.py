"""skisnow/commands/sledge.py: ``skisnow sledge``."""
import json

from skisnow.cli import main


def test_sledge_runs_and_writes_its_outputs(tmp_path, capsys):
    out = tmp_path / "sledge"
    args = ["sledge", "--time", "0.3", "--step", "0.005", "--elements", "4", "--out", str(out)]
    assert main(args) == 0
    assert (out / "sledge.png").stat().st_size > 10_000
    summary = json.loads((out / "sledge-summary.json").read_text())
    assert summary["howe_radius_m"] > 10 and summary["assumptions"]["edge_angle_deg"] == 18.0
    header = (out / "sledge.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "right.tail_penetration" in header
    assert main(args) == 0                                     # our own files: replaced
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "sledge.png").write_text("mine")
    assert main(["sledge", "--time", "0.1", "--out", str(foreign)]) == 2
    assert "not written by 'skisnow sledge'" in capsys.readouterr().err
    assert main(["sledge", "--edge-deg", "95", "--out", str(tmp_path / "x")]) == 2
    assert main(["sledge", "--ski", "nope", "--time", "0.1", "--out", str(tmp_path / "y")]) == 2
    assert "unknown ski preset 'nope'" in capsys.readouterr().err
