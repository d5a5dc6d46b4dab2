"""SPEC.toml validation: every mistake is a SpecError naming the file, the table and the key."""
import pytest

import analysis.studies.testing  # noqa: F401  (registers the test doubles)
from analysis.studies import SpecError, load_spec, parse_spec

STANDIN = "analysis.studies.testing:SKIING_EQUATION_STANDIN"


def spec_doc(**sweep):
    doc = {"sweep": {"model": STANDIN, "design": "lhs", "samples": 8, **sweep},
           "parameters": {"speed": {"range": [8.0, 12.0]}}}
    return doc


def test_valid_spec_reads_axes_fixed_outputs_and_out_relative_to_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(f'''
[sweep]
model = "{STANDIN}"
design = "grid"
out = "results/a"
outputs = ["r", "converged"]
[parameters]
speed = {{ range = [8.0, 12.0], steps = 3 }}
ski = ["A", "B"]
[fixed]
mass = 70.0
''')
    spec = load_spec(path)
    assert spec.model.name == "skiing_equation_standin"
    assert spec.axis_names == ["speed", "ski"]
    assert spec.axes[1].values == ("A", "B")
    assert spec.fixed == {"mass": 70.0}
    assert spec.outputs == ("r", "converged")
    assert spec.out == tmp_path / "results" / "a"
    assert spec.base_point()["mass"] == 70.0 and spec.base_point()["slope_deg"] == 20.0


@pytest.mark.parametrize("change, words", [
    ({"parameters": {"sped": {"range": [1.0, 2.0]}}}, ["[parameters]", "unknown parameter 'sped'", "speed"]),
    ({"fixed": {"weight": 80.0}}, ["[fixed]", "unknown parameter 'weight'"]),
    ({"parameters": {"speed": {"range": [12.0, 8.0]}}}, ["speed", "empty range"]),
    ({"parameters": {"speed": {"range": [8.0, 8.0]}}}, ["speed", "empty range"]),
    ({"parameters": {"speed": {"values": []}}}, ["speed", "empty list of values"]),
    ({"parameters": {"speed": {"range": [8.0, 99.0]}}}, ["speed", "above the valid range"]),
    ({"parameters": {"ski": {"values": ["A", "C"]}}}, ["ski", "'C' is not one of"]),
    ({"parameters": {"ski": {"range": [1, 2]}}}, ["ski", "choice"]),
    ({"parameters": {"speed": {"range": [8.0, 9.0], "steps": 3}}}, ["steps apply to grid designs only"]),
    ({"parameters": {"speed": {"range": [8.0, 9.0], "step": 3}}}, ["unknown key(s) ['step']"]),
    ({"parameters": {}}, ["no parameter to sweep"]),
    ({"fixed": {"speed": 9.0}}, ["[fixed]", "also swept"]),
    ({"sweep": {"samples": 0}}, ["[sweep]", "samples"]),
    ({"sweep": {"design": "sobol", "samples": 100}}, ["power of 2", "64 or 128"]),
    ({"sweep": {"design": "random"}}, ["design must be one of"]),
    ({"sweep": {"outputs": ["radius"]}}, ["unknown output(s) ['radius']"]),
    ({"sweep": {"model": "no_such_model"}}, ["no study model named 'no_such_model'"]),
    ({"sweep": {"sample": 8}}, ["unknown key(s) ['sample']"]),
    ({"plots": [{"kind": "scatter", "x": "phi", "y": "r"}]}, ["plot 1", "x = 'phi' is not a column"]),
    ({"sensitivity": {"outputs": ["r"]}}, ["[sensitivity]", "saltelli"]),
])
def test_bad_specs_are_clear_errors(change, words):
    doc = spec_doc()
    for table, value in change.items():
        if table == "sweep":
            doc["sweep"].update(value)
        else:
            doc[table] = value
    with pytest.raises(SpecError) as err:
        parse_spec(doc, source="study.toml")
    message = str(err.value)
    assert message.startswith("study.toml: ")
    for word in words:
        assert word in message


def test_grid_needs_steps_and_saltelli_needs_ranges():
    doc = spec_doc(design="grid")
    doc["sweep"].pop("samples")
    with pytest.raises(SpecError, match="steps >= 2"):
        parse_spec(doc)
    doc = spec_doc(design="saltelli")
    doc["parameters"]["ski"] = ["A", "B"]
    with pytest.raises(SpecError, match="continuous ranges"):
        parse_spec(doc)


def test_invalid_toml_and_missing_file_name_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[sweep\nmodel = 1\n")
    with pytest.raises(SpecError, match="broken.toml: invalid TOML"):
        load_spec(path)
    with pytest.raises(SpecError, match="nothere.toml: sweep description not found"):
        load_spec(tmp_path / "nothere.toml")
