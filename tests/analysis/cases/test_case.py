import pytest

from analysis.cases import CaseError, load_case, write_case


def straight_run(tmp_path, **over):
    known = {"mass": 80.0, "air_density": 1.0}
    known.update(over)
    return write_case(tmp_path / "c", "straight_run",
                      {"profile": {"x": [0.0, 10.0, 20.0], "z": [5.0, 3.0, 0.0]},
                       "times": {"x": [5.0, 15.0], "t": [1.0, 2.0]}},
                      known=known, noise={"sigma_t": 1e-4}, title="demo")


def test_round_trip_and_defaults(tmp_path):
    case = load_case(straight_run(tmp_path))
    assert case.experiment == "straight_run" and case.title == "demo"
    assert case.known["g"] == pytest.approx(9.806)
    assert case.noise == {"sigma_t": 1e-4}
    assert list(case.table("times")["t"]) == [1.0, 2.0]
    assert case.warnings == []


def test_unknown_keys_warn_not_crash(tmp_path):
    folder = straight_run(tmp_path, wind=3.0)
    toml = folder / "case.toml"
    toml.write_text(toml.read_text() + "\n[extra]\na = 1\n")
    case = load_case(folder)
    assert any("wind" in w for w in case.warnings) and any("extra" in w for w in case.warnings)


def test_missing_required_known_and_bad_kind(tmp_path):
    folder = straight_run(tmp_path)
    toml = folder / "case.toml"
    toml.write_text(toml.read_text().replace("mass = 80.0\n", ""))
    with pytest.raises(CaseError, match="needs 'mass'"):
        load_case(folder)
    toml.write_text('experiment = "slalom"\n')
    with pytest.raises(CaseError, match="unknown experiment 'slalom'"):
        load_case(folder)


def test_never_overwrites_without_being_asked(tmp_path):
    folder = straight_run(tmp_path)
    with pytest.raises(FileExistsError):
        straight_run(tmp_path)
    assert load_case(folder).experiment == "straight_run"


def test_negative_mass_is_named(tmp_path):
    with pytest.raises(CaseError, match="mass must be > 0"):
        load_case(straight_run(tmp_path, mass=-1.0))
