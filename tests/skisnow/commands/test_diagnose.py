"""``skisnow diagnose`` and ``skisnow demo`` (a bare ``skisnow``): tables, JSON, report, one-line errors."""
import json

from analysis.track.synthetic import DESIGNS, write_turn_case
from skisnow.cli import main
from skisnow.commands.demo import demo_case


def test_diagnose_prints_the_table_and_writes_json_and_report(tmp_path, capsys):
    case = tmp_path / "case"
    write_turn_case(case, "sideslip", 0.008, design=DESIGNS["sparse"], seed=8)
    out_json, out_html = tmp_path / "d.json", tmp_path / "r.html"
    assert main(["diagnose", str(case), "--json", str(out_json), "--report", str(out_html), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "ranking against base:" in printed and "error ladder:" in printed
    assert "verdict: missing effect: sideslip" in printed
    doc = json.loads(out_json.read_text())
    assert doc["missing_effect"] == "sideslip" and doc["experiment"] == "turn_track"
    assert "data:image/png;base64," in out_html.read_text()


def test_add_flag_adds_the_effect_by_hand(tmp_path, capsys):
    case = tmp_path / "case"
    write_turn_case(case, "penetration", 0.003, design=DESIGNS["sparse"], seed=9)
    assert main(["diagnose", str(case), "--add", "penetration", "--no-auto", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "base + penetration  user" in printed


def test_bad_input_ends_with_one_line_and_exit_code_2(tmp_path, capsys):
    assert main(["diagnose", str(tmp_path / "nothing")]) == 2
    assert "no case.toml" in capsys.readouterr().err
    case = tmp_path / "case"
    write_turn_case(case, None, design=DESIGNS["sparse"], seed=10)
    assert main(["diagnose", str(case), "--add", "no_such_effect", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "unknown effect 'no_such_effect'" in err and len(err.strip().splitlines()) == 1
    (case / "tracks.csv").write_text("run,x\n1,2\n")
    assert main(["diagnose", str(case), "--quiet"]) == 2
    assert "tracks.csv, line 1: missing required column(s) ['y']" in capsys.readouterr().err
    mine = tmp_path / "mine.json"
    mine.write_text("{}")
    write_turn_case(tmp_path / "ok", None, design=DESIGNS["sparse"], seed=10)
    assert main(["diagnose", str(tmp_path / "ok"), "--json", str(mine), "--quiet"]) == 2
    assert "not written by skisnow diagnose" in capsys.readouterr().err and mine.read_text() == "{}"


def test_bare_skisnow_runs_the_demo_and_writes_its_report(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main([]) == 0
    printed = capsys.readouterr().out
    assert "missing effect found: penetration" in printed and "error ladder" in printed
    out = tmp_path / "skisnow-output" / "demo"
    assert (out / "report.html").is_file() and json.loads((out / "diagnosis.json").read_text())["missing_effect"] == "penetration"
    (out / "report.html").write_text("someone else's report")
    assert main(["demo", "--quiet"]) == 2
    assert "not written by skisnow diagnose" in capsys.readouterr().err
    assert demo_case().is_dir()


def test_feature_trend_flag_turns_a_trend_left_in_the_residuals_into_unexplained(tmp_path, capsys):
    """A turn whose radius shrinks along the track at 3 x the noise (seed 9025): effective_radius takes it
    up all but a trend in arc length.  The split (first and second half of every run) flags it always;
    --feature-trend adds the trend check, which flags it as well (docs/diagnosis.md)."""
    from analysis.track.benchmark_cases import SIGMA, write_noisy_case
    from analysis.track.synthetic import value_for_strength

    case = tmp_path / "shrinking"
    value = value_for_strength("shrinking", 3.0, design=DESIGNS["sweep"], sigma=SIGMA, seed=9025)
    write_noisy_case(case, "shrinking", value, design=DESIGNS["sweep"], kind="white", seed=9025)
    verdicts = {}
    for flags in ([], ["--feature-trend"]):
        out = tmp_path / f"d{len(flags)}.json"
        assert main(["diagnose", str(case), "--json", str(out), "--quiet", *flags]) == 0
        doc = json.loads(out.read_text())
        verdicts[bool(flags)] = (doc["missing_effect"], doc["unexplained"],
                                 [s["check"] for s in doc["suspicious"]], doc["options"]["feature_trend"])
    capsys.readouterr()
    assert verdicts[False] == ("effective_radius", True, ["split"], False)
    assert verdicts[True] == ("effective_radius", True, ["split", "feature_trend"], True)
