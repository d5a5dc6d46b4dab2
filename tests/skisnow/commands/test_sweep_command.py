"""``skisnow sweep``: results on success, one-line errors (exit 2) that leave existing files alone."""
import pytest

from skisnow.cli import main

SPEC = """
[sweep]
model = "analysis.studies.testing:SKIING_EQUATION_STANDIN"
design = "grid"

[parameters]
speed = { range = [6.0, 12.0], steps = 4 }
"""


def snapshot(folder):
    return {p.relative_to(folder): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_sweep_writes_tables_and_plots_and_resumes(tmp_path, capsys):
    spec = tmp_path / "study.toml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "4 points: 4 ok, 0 failed; 4 computed" in printed
    assert {"run.json", "points.jsonl", "results.csv", "results.parquet"} <= {p.name for p in out.iterdir()}
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(out), "--quiet"]) == 0
    assert "4 points: 4 ok, 0 failed; 0 computed in" in capsys.readouterr().out


def test_default_output_folder_is_named_after_the_spec(tmp_path, monkeypatch):
    spec = tmp_path / "study.toml"
    spec.write_text(SPEC)
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", str(spec), "--workers", "0", "--quiet", "--no-plots"]) == 0
    assert (tmp_path / "skisnow-output" / "sweep" / "study" / "results.csv").is_file()


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.replace("speed =", "sped ="), "[parameters] unknown parameter 'sped'"),
    (lambda s: s.replace("[6.0, 12.0]", "[12.0, 6.0]"), "[parameters] speed: empty range [12.0, 6.0]"),
])
def test_bad_spec_is_a_one_line_error_and_writes_nothing(tmp_path, capsys, edit, message):
    spec = tmp_path / "study.toml"
    spec.write_text(edit(SPEC))
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"skisnow: error: {spec}: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_folder_with_another_sweep_is_refused_and_untouched(tmp_path, capsys):
    spec = tmp_path / "study.toml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(out), "--quiet"]) == 0
    before = snapshot(out)
    spec.write_text(SPEC.replace("steps = 4", "steps = 5"))
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(out), "--quiet"]) == 2
    assert "already holds the results of another run" in capsys.readouterr().err
    assert snapshot(out) == before


def test_scheduler_and_workers_exclude_each_other(tmp_path, capsys):
    spec = tmp_path / "study.toml"
    spec.write_text(SPEC)
    assert main(["sweep", str(spec), "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"]) == 2
    assert "exclude each other" in capsys.readouterr().err


def test_model_modules_missing_are_skipped_broken_ones_reported(tmp_path, monkeypatch):
    from skisnow.commands import sweep

    (tmp_path / "broken_models_mod.py").write_text("import no_such_dependency_xyz\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(sweep, "STUDY_MODEL_MODULES", ("no_such_package_xyz.studies", "broken_models_mod"))
    problems = sweep.load_study_models()
    assert list(problems) == ["broken_models_mod"] and "no_such_dependency_xyz" in problems["broken_models_mod"]
