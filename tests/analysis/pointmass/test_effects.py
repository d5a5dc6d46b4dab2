"""The effect ids of shared/CASES.md are registered with the diagnosis and build the right models."""
import pytest

from analysis.cases import load_case
from analysis.diagnosis import effects_for, experiment_factory, get_effect
from analysis.fitting import Parameter
from analysis.pointmass import EFFECTS, StraightRun
from analysis.pointmass.experiment import FrictionExperiment
from analysis.pointmass.synthetic import straight_run_case


def test_effects_are_registered_for_both_kinds():
    for kind in ("straight_run", "traverse"):
        ids = {e.id for e in effects_for(kind)}
        assert {"velocity_friction", "reynolds_drag", "load_friction"} <= ids
    assert experiment_factory("straight_run") == FrictionExperiment.from_case
    assert experiment_factory("traverse") == FrictionExperiment.from_case
    eff = get_effect("reynolds_drag")
    assert [p.name for p in eff.parameters] == ["drag_drop", "v_crit"]
    assert all(isinstance(p, Parameter) and p.lower <= p.start <= p.upper for e in EFFECTS.values()
               for p in e.parameters)
    assert get_effect("load_friction").signature == "normal_force"
    assert get_effect("velocity_friction").signature == "speed"


def test_effect_fit_starts_from_the_base_fit_and_nests_it(tmp_path):
    exp = StraightRun.from_case(load_case(straight_run_case(tmp_path / "r", seed=5)))
    base = exp.fit()
    for effect in EFFECTS:
        fit = exp.fit(effects=[effect], start=base)
        assert set(base.names) <= set(fit.names)
        assert fit.rss <= base.rss * (1 + 1e-6)   # nested: adding an effect cannot raise the misfit
        assert set(fit.features) == {"time", "position", "speed", "normal_force"}
    with pytest.raises(ValueError, match="unknown effect"):
        exp.fit(effects=["wind"])
