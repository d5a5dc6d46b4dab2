"""The carved turn as a sweep model: the same numbers as a direct solve, failures with reasons,
identical results serially and on two Dask workers."""
import math

import pytest

from analysis.studies import run_points
from exudyn_models.ski import ski_A
from exudyn_models.snow import ElasticSnow
from exudyn_models.turn import CarvedTurnSolver, TurnConditions
from exudyn_models.turn.study import CARVED_TURN, evaluate
from skisnow.cli import main


def point(**over):
    p = CARVED_TURN.defaults()
    p.update(elements=16, refine="no", **over)
    return p


def test_a_point_is_the_carved_turn():
    out = evaluate(point(traverse_deg=90.0))
    direct = CarvedTurnSolver(ski_A(), ElasticSnow(6.25e6), elements=16, refine=False).solve(
        TurnConditions.from_degrees(80, 9, 20, 90))
    assert out["converged"] and out["r"] == pytest.approx(direct.radius, rel=1e-9)
    assert out["phi_deg"] == pytest.approx(math.degrees(direct.edge_angle), rel=1e-9)
    assert out["r_hard"] == pytest.approx(15.8 * math.cos(direct.edge_angle), rel=1e-4)


def test_design_variants_change_the_ski():
    base = evaluate(point(traverse_deg=45.0))
    tighter = evaluate(point(traverse_deg=45.0, sidecut_radius=12.0))
    softer = evaluate(point(traverse_deg=45.0, EI_scale=0.5))
    assert tighter["ski_radius"] == pytest.approx(12.0, rel=1e-3) and tighter["r"] < base["r"]
    assert softer["r"] < base["r"]
    with pytest.raises(ValueError, match="can be changed for skis"):
        evaluate(point(ski="4.1-V", sidecut_radius=12.0))


def test_no_carved_turn_is_a_failed_point_with_its_reason():
    out = evaluate(point(speed=16.0, traverse_deg=135.0))
    assert out["converged"] is False and "no carved turn" in out["reason"]


def test_serial_and_two_workers_give_identical_records(client):
    points = [point(traverse_deg=b, speed=v) for b in (45.0, 135.0) for v in (9.0, 16.0)]
    serial = run_points(evaluate, points, workers=0, progress=False)
    parallel = run_points(evaluate, points, scheduler=client, progress=False)
    strip = lambda rs: [(r.index, r.status, r.outputs, r.reason) for r in rs.records]  # noqa: E731
    assert strip(serial) == strip(parallel)
    assert [r.ok for r in serial.records].count(True) == 2


def test_skisnow_sweep_runs_the_carved_turn(tmp_path, capsys):
    spec = tmp_path / "turns.toml"
    spec.write_text('[sweep]\nmodel = "carved_turn"\ndesign = "grid"\n\n'
                    '[parameters]\ntraverse_deg = { values = [45.0, 90.0, 135.0] }\n\n'
                    '[fixed]\nelements = 16\nrefine = "no"\n')
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert "3 points: 3 ok, 0 failed" in capsys.readouterr().out
    assert (tmp_path / "out" / "results.csv").is_file()


def test_traverse_0_is_schussing_as_on_the_command_line():
    out = evaluate(point(traverse_deg=0.0))
    from exudyn_models.beam import G
    normal = 80.0 * G * math.cos(math.radians(20.0))      # N = m g cos(alpha), Eq. 5.10; 737 N in Sec. 5.3
    assert out["converged"] and out["r"] == math.inf and out["phi_deg"] == 0.0
    assert out["Fz"] == pytest.approx(normal, rel=1e-9)
