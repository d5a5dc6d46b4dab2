"""The point-mass model: one geometry (the constraint), one friction law, one drag law.

Equation of motion along the path (the ODE in arc length equivalent to the
constrained system Eq. 2.11-2.21; for the plane traverse it is Eq. 2.22):

    dq/dt = v dq/ds(q)
    dv/dt = a_t(q) - mu_eff(t, v, N) N/m - rho CdA_eff(t, v) v^2 / (2 m),
    N/m   = normal force per unit mass from the constraint, curvature included,

with the variational equations for every parameter (Eq. 2.26-2.28, generalized)

    dS/dt = (df/dy) S + df/dp,   S(0) = (0, e_v0),

where p collects the friction law's, the drag law's parameters and v0.
Submodels are chosen by name (PyBaMM style) or by effect id (docs/cases.md):
``PointMassModel(profile, mass=85, air_density=1.0, friction="velocity", drag="crisis")``
or ``PointMassModel(profile, ..., effects=["velocity_friction"])``.
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from ..fitting import Parameter
from .effects import effect_id, resolve_submodels
from .forces import DragLaw, FrictionLaw
from .schema import G_DEFAULT


class PointMassModel:
    """Geometry + friction law + drag law + the initial speed v0 (a fitted parameter)."""

    def __init__(self, geometry, *, mass: float, air_density: float, g: float = G_DEFAULT,
                 friction: str | Sequence[str] | FrictionLaw | None = None,
                 drag: str | DragLaw | None = None, effects: Sequence = (),
                 v0: Parameter | None = None):
        for name, value in (("mass", mass), ("air_density", air_density), ("g", g)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        self.geometry = geometry
        self.mass = float(mass)
        self.air_density = float(air_density)
        self.g = float(g)
        self.effects = tuple(effect_id(e) for e in effects)
        self.friction, self.drag = resolve_submodels(friction, drag, tuple(effects))
        self.v0 = v0 or Parameter("v0", 5.0, 0.0, 60.0, "m/s", "initial speed")
        self.parameters: tuple[Parameter, ...] = (tuple(self.friction.parameters)
                                                  + tuple(self.drag.parameters) + (self.v0,))
        self.names = [p.name for p in self.parameters]
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"parameter names collide in this model: {self.names}")
        self._nf = len(self.friction.parameters)
        self._nd = len(self.drag.parameters)
        self.breakpoints = tuple(sorted(set(self.friction.breakpoints) | set(self.drag.breakpoints)))
        self.typical = {**self.friction.typical, **self.drag.typical}

    # -- parameters -------------------------------------------------------------
    def describe(self) -> str:
        return (f"{self.geometry.kind}: friction {self.friction.describe()}, drag {self.drag.describe()}"
                + (f", effects {list(self.effects)}" if self.effects else ""))

    def with_parameters(self, starts: Mapping[str, float] | None = None,
                        bounds: Mapping[str, tuple[float, float]] | None = None) -> list[Parameter]:
        """The parameter list with start values (clipped to the bounds) and bounds replaced."""
        out = []
        for p in self.parameters:
            lo, hi = (bounds or {}).get(p.name, (p.lower, p.upper))
            start = (starts or {}).get(p.name, p.start)
            start = min(max(float(start), lo), hi)
            out.append(Parameter(p.name, start, lo, hi, p.unit, p.description))
        return out

    def vector(self, values: Mapping[str, float] | Sequence[float]) -> np.ndarray:
        """Parameter vector in model order from a mapping (missing names: the start values)."""
        if isinstance(values, Mapping):
            unknown = set(values) - set(self.names)
            if unknown:
                raise ValueError(f"unknown parameter(s) {sorted(unknown)} for this model; it has {self.names}")
            return np.array([float(values.get(p.name, p.start)) for p in self.parameters])
        vec = np.asarray(values, dtype=float)
        if vec.shape != (len(self.names),):
            raise ValueError(f"expected {len(self.names)} parameter values {self.names}, got shape {vec.shape}")
        return vec

    def as_dict(self, p: Sequence[float]) -> dict[str, float]:
        return dict(zip(self.names, (float(a) for a in p)))

    # -- forces -----------------------------------------------------------------
    def forces(self, t: float, tw: float, q: float, v: float, p: Sequence[float]):
        """(N [N], friction force [N], drag force [N], mu_eff, CdA_eff, contact per mass) at one state."""
        local = self.geometry.local(q, v, self.g)
        n, contact = local[5], local[8]
        mu = self.friction.coefficient(t, tw, v, n / self.g, p[:self._nf])[0]
        cda = self.drag.area(t, tw, v, p[self._nf:self._nf + self._nd])[0]
        m = self.mass
        return m * n, m * mu * n, 0.5 * self.air_density * cda * v * v, mu, cda, contact

    def rhs(self, t: float, tw: float, y, p, sensitivities: bool = True) -> list[float]:
        """d/dt of (q, v[, S_q (k), S_v (k)]) at time t (``tw`` inside the window)."""
        q, v = y[0], y[1]
        nf, nd = self._nf, self._nd
        (qdot, dqdot_dq, dqdot_dv, at, dat, n, dn_dq, dn_dv, _) = self.geometry.local(q, v, self.g)
        g = self.g
        mu, dmu_dv, dmu_dl, dmu_dp = self.friction.coefficient(t, tw, v, n / g, p[:nf])
        cda, dcda_dv, dcda_dp = self.drag.area(t, tw, v, p[nf:nf + nd])
        c = 0.5 * self.air_density / self.mass
        vdot = at - mu * n - c * cda * v * v
        if not sensitivities:
            return [qdot, vdot]
        k = len(p)
        dphi_dn = mu + n * dmu_dl / g
        a_vq = dat - dphi_dn * dn_dq
        a_vv = -(n * dmu_dv + dphi_dn * dn_dv) - c * (dcda_dv * v * v + 2.0 * cda * v)
        out = [qdot, vdot]
        sq = y[2:2 + k]
        sv = y[2 + k:2 + 2 * k]
        out.extend(dqdot_dq * sq[j] + dqdot_dv * sv[j] for j in range(k))
        fp = [-n * d for d in dmu_dp] + [-c * v * v * d for d in dcda_dp] + [0.0]
        out.extend(a_vq * sq[j] + a_vv * sv[j] + fp[j] for j in range(k))
        return out

    def initial_state(self, p, sensitivities: bool = True) -> np.ndarray:
        k = len(self.names)
        y0 = np.zeros(2 + 2 * k if sensitivities else 2)
        y0[0] = self.geometry.q_start
        y0[1] = p[-1]
        if sensitivities:
            y0[2 + k + k - 1] = 1.0   # dv/dv0 = 1 at t = 0
        return y0
