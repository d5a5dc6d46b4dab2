"""Entry-point modules are imported once; a failing one is reported, not raised."""
from importlib import metadata

from analysis import plugins
from analysis.plugins import EntryPointModules


def test_failing_module_is_reported_and_the_others_still_load(monkeypatch):
    eps = [metadata.EntryPoint("good", "json", "g"), metadata.EntryPoint("bad", "no_such_module_xyz:X", "g")]
    calls = []
    monkeypatch.setattr(plugins.metadata, "entry_points", lambda group: calls.append(group) or eps)
    loader = EntryPointModules("g")
    errors = loader.load()
    assert list(errors) == ["bad"] and "ModuleNotFoundError" in errors["bad"]
    assert "failed to import" in loader.hint("bad") and loader.hint("good") == ""
    loader.load()
    assert calls == ["g"]  # only once
