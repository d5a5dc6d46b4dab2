"""fmu_wrappers/component.py: variables, life cycle, input checks, state."""
import math

import numpy as np
import pytest

from fmu_wrappers.component import (Component, ComponentError, StepRejected, Variable, input_, output,
                                    parameter)


class Decay(Component):
    """x' = -k x + u, integrated exactly over a step: x(t+h) = u/k + (x - u/k) exp(-k h)."""

    model_name = "Decay"
    variables = (parameter("k", 2.0, "1"), parameter("gain", 1.0, tunable=True),
                 input_("u", 0.0, "N"), output("x", 1.0, "m"), output("gx", 1.0, "m"))

    def _build(self):
        if self.values["k"] <= 0:
            raise ComponentError("Decay: parameter k must be > 0")
        self.x = 1.0

    def _advance(self, dt):
        k, u = self.values["k"], self.values["u"]
        self.x = u / k + (self.x - u / k) * math.exp(-k * dt)

    def _update_outputs(self):
        self.values["x"] = self.x
        self.values["gx"] = self.values["gain"] * self.x + self.values["u"]   # direct feedthrough

    def _model_state(self):
        return {"x": np.array([self.x])}

    def _set_model_state(self, arrays):
        self.x = float(arrays["x"][0])


def test_variable_rules():
    with pytest.raises(ValueError, match="causality"):
        Variable("a", "local", 0.0)
    with pytest.raises(ValueError, match="parameters are 'fixed' or 'tunable'"):
        Variable("a", "input", 0.0, variability="fixed")
    with pytest.raises(ValueError, match="only real"):
        Variable("a", "input", "text", variability="continuous")
    with pytest.raises(ValueError, match="unknown unit"):
        Variable("a", "input", 0.0, unit="furlong")
    assert parameter("p", True).kind == "boolean" and parameter("p", 3).kind == "integer"
    assert parameter("p", 1.0).variability == "fixed" and input_("u", 0.0).variability == "continuous"


def test_steps_match_the_exact_solution():
    c = Decay()
    c.set("u", 0.5)
    c.initialize(0.0)
    t = 0.0
    for h in (0.1, 0.25, 0.05):          # variable communication steps
        c.step(t, h)
        t += h
    exact = 0.25 + (1.0 - 0.25) * math.exp(-2.0 * t)
    assert c.get("x") == pytest.approx(exact, rel=1e-14)
    assert c.time == pytest.approx(0.4)


def test_outputs_follow_inputs_set_after_a_step():
    c = Decay()
    c.initialize()
    c.step(0.0, 0.1)
    before = c.get("gx")
    c.set("u", 3.0)
    assert c.get("gx") == pytest.approx(before + 3.0)


def test_errors_name_the_cause():
    c = Decay()
    c.set("k", -1.0)
    with pytest.raises(ComponentError, match="k must be > 0"):
        c.initialize()
    c = Decay()
    c.initialize()
    with pytest.raises(ComponentError, match="fixed"):
        c.set("k", 3.0)
    with pytest.raises(ComponentError, match="output"):
        c.set("x", 3.0)
    with pytest.raises(ComponentError, match="no variable"):
        c.set("nope", 3.0)
    c.set("u", float("nan"))
    with pytest.raises(StepRejected, match="u of Decay are not finite"):
        c.step(0.0, 0.1)
    c.set("u", 0.0)
    with pytest.raises(StepRejected, match="but Decay is at"):
        c.step(0.5, 0.1)
    with pytest.raises(StepRejected, match="positive"):
        c.step(0.0, 0.0)
    c.step(0.0, 0.1)                    # still usable after the rejections
    assert c.time == pytest.approx(0.1)


def test_state_round_trip_and_refusals():
    c = Decay()
    c.initialize()
    c.step(0.0, 0.1)
    saved = c.get_state()
    c.set("gain", 5.0)
    c.step(0.1, 0.2)
    first = (c.get("x"), c.get("gx"), c.time)
    c.set_state(saved)
    assert c.get("gain") == 1.0 and c.time == pytest.approx(0.1)
    c.set("gain", 5.0)
    c.step(0.1, 0.2)
    assert (c.get("x"), c.get("gx"), c.time) == first
    other = Decay()
    other.set("k", 3.0)
    other.initialize()
    with pytest.raises(ComponentError, match="other fixed parameters"):
        c.set_state(other.get_state())
    with pytest.raises(ComponentError, match="belongs to"):
        c.set_state({**saved, "model_name": "Other"})
