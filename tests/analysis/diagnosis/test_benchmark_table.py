"""The goal table over the benchmark's studies (analysis/diagnosis/benchmark_table.py): counts by hand."""
from analysis.diagnosis.benchmark_table import cell, goal_table, meets, misses, rows


def lib(truth, first, verdict, final=1.0, **kw):
    return {"kind": "traverse", "truth": truth, "in_library": True, "first": first, "verdict": verdict,
            "missing_effect": None if verdict in ("none", "confounded", "unexplained") else verdict,
            "final_rms_sigma": final, "detectable": True, "distinguishable": True, "unexplained": False, **kw}


def null(named=None, **kw):
    return {"kind": "traverse", "truth": "none", "in_library": True, "first": "reynolds_drag",
            "verdict": named or "none", "missing_effect": named, "final_rms_sigma": 1.0, "unexplained": False, **kw}


def outside(flag, verdict, **kw):
    return {"kind": "traverse", "truth": "head_wind", "in_library": False, "first": "reynolds_drag",
            "verdict": verdict, "missing_effect": None, "final_rms_sigma": 1.0, "detectable": True,
            "distinguishable": True, "unexplained": flag, **kw}


def two(both, **kw):
    return {"kind": "traverse", "effects": ["velocity_friction", "reynolds_drag"], "both": both, **kw}


def test_one_row_counted_by_hand():
    recs = ([lib("velocity_friction", "velocity_friction", "velocity_friction", 1.1)] * 9
            + [lib("velocity_friction", "reynolds_drag", "reynolds_drag", 1.0),
               lib("velocity_friction", "velocity_friction", "velocity_friction", 1.3),
               lib("load_friction", "reynolds_drag", "none", detectable=False)]          # not scored
            + [null()] * 19 + [null("load_friction")]
            + [outside(True, "load_friction"), outside(False, "unexplained"), outside(False, "reynolds_drag")]
            + [two(True), two(False)])
    c = cell(recs)
    assert c["cases"] == len(recs)
    assert c["top1"] == (10, 11)            # 9 + the 1.3 one; the drag one misses; the undetectable is not scored
    assert c["false_positives"] == (1, 20)
    assert c["outside_flagged"] == (2, 3)   # the flag or the verdict
    assert c["both_of_two"] == (1, 2)
    assert c["final_within"] == (9, 10) and c["final_max"] == 1.3
    ok = meets(c)
    assert ok == {"top1": True, "false_positives": True, "outside_flagged": False, "final": False}
    assert len(misses(recs)) == 1 + 1 + 1


def test_rows_by_generator_and_noise_kind():
    recs = [null(noise="correlated"), null(noise_kind="misdeclared", generator="independent"),
            dict(null(), kind="turn_track"), null()]
    keys = [k for k, _ in rows(recs)]
    # the main benchmark's "correlated" is the ar row; turn tracks' main generator is independent
    assert keys == [("ours", "white"), ("ours", "ar"), ("independent", "white"), ("independent", "misdeclared")]
    table = goal_table(recs)
    assert table.splitlines()[0].startswith("| generator | noise kind | cases | right top-1")
    assert "| ours | white | 1 | - | - | 0 / 1 (0 %) | - | - |" in table
    assert [k for k, _ in rows(recs, by_kind=True)][0] == ("ours", "white", "traverse")


def test_below_goal_is_marked():
    recs = [null("reynolds_drag"), null()]
    assert "1 / 2 (50 %) (below goal)" in goal_table(recs)


def test_the_bench_command_builds_the_table_from_records_files(tmp_path, capsys):
    import importlib.util
    import json
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "benchmarks" / "bench_diagnosis.py"
    spec = importlib.util.spec_from_file_location("bench_diagnosis_for_test", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps({"records": [null(), null("reynolds_drag")]}))
    b.write_text(json.dumps({"records": [null(noise_kind="ar", generator="independent")]}))
    assert bench.main(["--table", str(a), str(b)]) == 0
    out = capsys.readouterr().out
    assert "| ours | white | 2 |" in out and "| independent | ar | 1 |" in out
    assert "1 case(s) miss a goal" in out and "reynolds_drag named" in out
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([1, 2]))
    assert bench.main(["--table", str(bad)]) == 2
    assert "bad.json has no 'records' list" in capsys.readouterr().err
