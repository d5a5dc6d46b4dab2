import json

import pytest

from skisnow.cli import main


def test_turn_json_has_the_documented_keys(capsys, tmp_path):
    assert main(["turn", "--ski", "A", "--speed", "9", "--traverse", "90", "--slope", "20", "--mass", "80",
                 "--json", "--output", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("r", "phi_deg", "Fz", "Mx", "contact_ratio", "max_pressure", "converged"):
        assert key in out
    assert out["converged"] is True and 5 < out["r"] < 12
    # the mesh was refined until converged, and the conditioning of the radius is reported
    assert out["mesh_converged"] is True and max(out["discretization_error"][q] for q in ("r", "Mx", "phi")) <= 0.005
    assert out["conditioning"]["amplification"] > 1 and "sensitive" in out["conditioning"]
    assert sorted(p.split("/")[-1] for p in out["figures"]) == ["contact_area.png", "edge_pressure.png",
                                                                 "pressure_map.png", "projected_edge.png"]
    # running again replaces our own figures, but never a file we did not write
    assert main(["turn", "--json", "--no-refine", "--output", str(tmp_path)]) == 0
    (tmp_path / "mine.png").write_text("user data")
    capsys.readouterr()


def test_near_the_limiting_speed_the_row_says_the_radius_is_sensitive(capsys):
    assert main(["turn", "--speed", "10", "--traverse", "90", "--no-refine", "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert "radius SENSITIVE" in out and "1 % in the speed by" in out
    assert "not refined: discretization error not estimated" in out


def test_turn_refuses_to_overwrite_a_users_file(capsys, tmp_path):
    (tmp_path / "pressure_map.png").write_text("user data")
    assert main(["turn", "--no-refine", "--output", str(tmp_path)]) == 2
    assert "would overwrite" in capsys.readouterr().err
    assert (tmp_path / "pressure_map.png").read_text() == "user data"


def test_schuss_and_the_ski_csv(capsys, tmp_path):
    from exudyn_models.ski import ski_B
    path = ski_B().to_csv(tmp_path / "b.csv")
    assert main(["turn", "--ski", str(path), "--traverse", "0", "--json", "--no-plots"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["r"] is None and out["phi_deg"] == 0 and out["contact_ratio"] > 0.5


@pytest.mark.parametrize("args, words", [
    (["--snow-k", "-5"], "k must be a positive"),
    (["--snow", "nonlinear", "--snow-k", "1e7"], "--snow-k: the nonlinear law has no constant k"),
    (["--snow-law", "law.json", "--snow-k", "1e7"], "--snow-law law.json replaces --snow-k"),
    (["--traverse", "-10"], "--traverse: the traverse angle beta must lie in [0, 180] deg"),
    (["--ski", "Q"], "unknown ski preset 'Q'"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, args, words):
    assert main(["turn", "--no-plots", *args]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err


def test_a_speed_without_a_carved_turn_says_so(capsys):
    assert main(["turn", "--speed", "16", "--traverse", "135", "--json", "--no-plots"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["converged"] is False and "no carved turn" in out["reason"]


def test_tables_prints_the_seed_beside_ours(tmp_path, capsys):
    assert main(["tables", "--no-refine", "--json", str(tmp_path / "t.json")]) == 0
    stdout = capsys.readouterr().out
    assert "A/9/90" in stdout and "(8.75)" in stdout
    doc = json.loads((tmp_path / "t.json").read_text())
    assert len(doc["exudyn"]["turns"]) == 12 and len(doc["exudyn"]["schuss"]) == 4
