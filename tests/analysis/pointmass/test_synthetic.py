"""The bundled demo cases are synthetic, labelled so, reproducible, and readable."""
from pathlib import Path

from analysis.cases import load_case
from analysis.pointmass import experiment_from_case
from analysis.pointmass.synthetic import write_bundled_cases

DATA = Path(__file__).parents[3] / "analysis" / "pointmass" / "data"


def test_bundled_cases_regenerate_identically_and_say_they_are_synthetic(tmp_path):
    written = write_bundled_cases(tmp_path)
    for folder in written:
        bundled = DATA / folder.name
        for f in folder.iterdir():
            assert (bundled / f.name).read_text() == f.read_text(), f.name
        case = load_case(bundled)
        assert "SYNTHETIC" in case.title
        assert "SYNTHETIC DATA, not a measurement" in (bundled / "case.toml").read_text()
        assert case.warnings == []
        experiment_from_case(case)
