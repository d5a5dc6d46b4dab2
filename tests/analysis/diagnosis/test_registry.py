"""Effects and experiment kinds: validation, registration, and discovery through the
``skisnow.experiments`` entry points of pyproject.toml in an uninstalled checkout."""
import pytest

from analysis.diagnosis import Effect, effects_for, experiment_kinds, get_effect, register_effect, unregister_effect
from analysis.fitting import Parameter
from analysis.plugins import PYPROJECT, checkout_entry_points


def test_effect_checks_its_null_values_and_starts():
    p = (Parameter("e", 0.01, 0.0, 1.0),)
    eff = Effect("x", ("turn_track",), p, null_values=(0.0,), starts=((0.5,),))
    assert eff.on_bound() == {"e": True} and eff.null == {"e": 0.0}
    assert eff.start_dicts() == [{"e": 0.01}, {"e": 0.5}]
    assert Effect("y", "turn_track").experiments == ("turn_track",)
    with pytest.raises(ValueError, match="1 null value"):
        Effect("z", ("turn_track",), p + (Parameter("f", 1.0),), null_values=(0.0,))
    with pytest.raises(ValueError, match="outside"):
        Effect("z", ("turn_track",), p, null_values=(2.0,))
    with pytest.raises(ValueError, match="start has 2"):
        Effect("z", ("turn_track",), p, starts=((0.1, 0.2),))
    with pytest.raises(ValueError, match="non-empty string id"):
        Effect("", ("turn_track",))


def test_the_entry_points_register_all_five_kinds():
    # installed (CI): the package metadata has the entry points; a bare checkout: pyproject.toml
    from importlib import metadata
    found = checkout_entry_points("skisnow.experiments", PYPROJECT) or metadata.entry_points(
        group="skisnow.experiments")
    names = {ep.name: ep.value for ep in found}
    assert {"turn_track": "analysis.track.experiment", "ski_load": "exudyn_models.ski_load.experiment",
            "straight_run": "analysis.pointmass.experiment", "traverse": "analysis.pointmass.experiment",
            "dlt": "analysis.dlt.experiment"}.items() <= names.items()
    assert {"turn_track", "ski_load", "straight_run", "traverse", "dlt"} <= set(experiment_kinds())
    assert [e.id for e in effects_for("dlt")] == ["lens_distortion", "camera_motion", "control_point_error",
                                                   "camera_sync"]
    assert [e.id for e in effects_for("traverse")] == ["velocity_friction", "reynolds_drag", "load_friction"]
    assert [e.id for e in effects_for("turn_track")][:3] == ["penetration", "effective_radius", "sideslip"]
    assert {e.id for e in effects_for("ski_load")} >= {"nonlinear_snow", "hypoplastic_snow", "stiffness_scale"}


def test_register_and_replace():
    eff = Effect("my_effect", ("turn_track",))
    register_effect(eff)
    try:
        assert get_effect("my_effect") is eff
        with pytest.raises(ValueError, match="already registered"):
            register_effect(Effect("my_effect", ("ski_load",)))
        register_effect(Effect("my_effect", ("ski_load",)), replace=True)
        assert get_effect("my_effect").experiments == ("ski_load",)
    finally:
        unregister_effect("my_effect")
    with pytest.raises(KeyError, match="unknown effect 'my_effect'"):
        get_effect("my_effect")


def test_a_checkout_reads_its_own_entry_points_not_those_of_another_installed_skisnow(tmp_path, monkeypatch):
    # Another skisnow installed (an older checkout, other module names) must not shadow this one's list.
    from importlib import metadata
    from analysis import plugins

    class Dist:
        metadata = {"Name": "skisnow"}

    stale = metadata.EntryPoint("turn_track", "analysis.track.old_module_name", "skisnow.experiments")
    other = metadata.EntryPoint("my_kind", "my_package.experiment", "skisnow.experiments")
    stale_from_skisnow = type("EP", (), {"name": stale.name, "value": stale.value, "dist": Dist()})()
    other_from_user = type("EP", (), {"name": other.name, "value": other.value, "dist": None})()
    monkeypatch.setattr(plugins.metadata, "entry_points", lambda group: [stale_from_skisnow, other_from_user])
    found = {ep.name: ep.value for ep in plugins.EntryPointModules("skisnow.experiments").entry_points()}
    assert found["turn_track"] == "analysis.track.experiment"
    assert found["my_kind"] == "my_package.experiment"
    wheel = tmp_path / "pyproject.toml"          # an unrelated project's pyproject.toml: not ours
    wheel.write_text('[project]\nname = "other"\n[project.entry-points."skisnow.experiments"]\nx = "y"\n')
    assert plugins.checkout_entry_points("skisnow.experiments", wheel) == []
