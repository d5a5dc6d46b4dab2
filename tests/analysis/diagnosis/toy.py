"""A linear toy experiment for the engine's tests: y = c0 + c1 x (+ effects), series of points.

Everything about it has a closed form (linear least squares), so the engine's
statistics (likelihood-ratio p-values, leave-one-out, intervals) can be checked
against exact results and Monte-Carlo frequencies.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.diagnosis import Effect
from analysis.diagnosis.experiment import Experiment
from analysis.fitting import Parameter


@dataclass(frozen=True)
class ToyEffect(Effect):
    """Adds ``shape(values, x)`` to the model."""

    def shape(self, values, x):
        raise NotImplementedError


@dataclass(frozen=True)
class Curve(ToyEffect):
    def shape(self, values, x):
        return values["beta"] * x ** 2


@dataclass(frozen=True)
class Shift(ToyEffect):
    def shape(self, values, x):
        return values["gamma"] * np.cos(3.0 * x)


@dataclass(frozen=True)
class Collinear(ToyEffect):
    def shape(self, values, x):
        return values["slope2"] * (x + 1e-4 * x ** 2)


@dataclass(frozen=True)
class Dead(ToyEffect):
    def shape(self, values, x):
        return 0.0 * values["dead"] * x


@dataclass(frozen=True)
class Wave(ToyEffect):
    def shape(self, values, x):
        return values["amp"] * np.sin(values["omega"] * x)


@dataclass(frozen=True)
class Broken(ToyEffect):
    def shape(self, values, x):
        raise ValueError("this user effect is broken")


CURVE = Curve("curve", ("toy",), (Parameter("beta", 0.1, 0.0, 10.0),), null_values=(0.0,), signature="x")
SHIFT = Shift("shift", ("toy",), (Parameter("gamma", 0.1, -10.0, 10.0),), null_values=(0.0,), signature="x")
COLLINEAR = Collinear("collinear", ("toy",), (Parameter("slope2", 0.1, -10.0, 10.0),), null_values=(0.0,))
DEAD = Dead("dead", ("toy",), (Parameter("dead", 0.5, 0.0, 1.0),), null_values=(0.0,))
WAVE = Wave("wave", ("toy",), (Parameter("amp", 0.5, 0.0, 5.0), Parameter("omega", 1.0, 0.1, 12.0)),
            starts=((0.5, 7.0),))
BROKEN = Broken("broken", ("toy",), (Parameter("b", 0.1, 0.0, 1.0),), null_values=(0.0,))


class ToyExperiment(Experiment):
    kind = "toy"
    measured = "y"
    unit = "1"
    series_name = "series"
    order_feature = "x"
    effect_class = ToyEffect

    def __init__(self, x, y, groups, sigma=None):
        super().__init__(sigma=sigma, title="toy")
        self.x = np.asarray(x, dtype=float)
        self.y = np.asarray(y, dtype=float)
        self._groups = np.asarray(groups)

    @property
    def groups(self):
        return self._groups

    def base_parameters(self):
        return [Parameter("c0", 0.0), Parameter("c1", 0.0)]

    def predict(self, values, effects):
        m = values["c0"] + values["c1"] * self.x
        for e in effects:
            m = m + e.shape(values, self.x)
        return m

    def residuals(self, values, effects):
        return self.y - self.predict(values, effects)

    def features(self, values, effects):
        return {"x": self.x}

    def simulate(self, values, effects, noise):
        return ToyExperiment(self.x, self.predict(values, effects) + noise, self._groups, self.sigma)


def toy_data(n_series=4, m=25, *, beta=0.0, sigma=0.1, rho=0.0, seed=0, known=True):
    rng = np.random.default_rng(seed)
    x = np.tile(np.linspace(-1.0, 1.0, m), n_series)
    groups = np.repeat(np.arange(n_series), m)
    noise = np.zeros(x.size)
    for g in range(n_series):
        e = rng.standard_normal(m)
        z = np.empty(m)
        z[0] = e[0]
        for t in range(1, m):
            z[t] = rho * z[t - 1] + np.sqrt(1 - rho * rho) * e[t]
        noise[groups == g] = sigma * z
    y = 0.3 + 0.7 * x + beta * x ** 2 + noise
    return ToyExperiment(x, y, groups, sigma if known else None)
