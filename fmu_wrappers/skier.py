r"""An external skier model: a point mass on a leg spring that leans into the turn and loads the binding.

The skier follows a turn of radius ``r`` at speed ``v`` on a slope of
inclination ``alpha``; ``beta`` is the angle between the horizontal of the
slope and the tangent to the track (Mössner, Sec. 4.2.1: ``beta`` runs from 0 to
180 deg through a turn from traverse to traverse).  In the frame turning with
the skier, per unit mass (Mössner, Eqs. 4.1-4.3):

.. math::

    a_L = v^2/r - g \sin\alpha \cos\beta, \qquad a_N = g\cos\alpha, \qquad
    g_e = \sqrt{a_L^2 + a_N^2} \quad (R = m g_e)

The resultant must pass through the loaded edge, so the equilibrium lean
from the slope normal is :math:`\varphi_{eq} = \operatorname{atan2}(a_L, a_N)`
(Mössner, Sec. 4.2.3: :math:`\tan\varphi_s = N/L` with :math:`\varphi_s` measured
from the snow surface, :math:`\varphi = \pi/2 - \varphi_s`).  The edge angle
follows the lean and the angulation ``gamma`` (Mössner, Sec. 4.2.3,
:math:`\varphi_s = \pi/2 - \vartheta + \gamma`), :math:`\vartheta = \varphi + \gamma`.

States ``u`` (CoM displacement along the load axis toward the snow), ``u'``,
``phi``, ``beta`` and the track position ``X, Y`` on the slope:

.. math::

    \dot\beta = v/r, \qquad \dot\varphi = (\varphi_{eq} - \varphi)/\tau, \qquad
    \dot X = v\cos\beta, \quad \dot Y = v\sin\beta

    m\,\ddot u = m g_e \cos(\varphi - \varphi_{eq}) - F, \qquad
    F = k\,(u - w) + c\,(\dot u - \dot w)

with the leg stiffness ``k``, damping ``c``, lean time constant ``tau`` and
the binding motion ``w``, ``w'`` along the load axis (positive into the snow,
the ski's reaction, an input).  ``F`` is the force the skier presses onto the
binding; in the frame of the edged ski it splits into the normal force
``F cos(gamma)``, the lateral force ``F sin(gamma)`` across the base, and the
edging torque ``F cos(gamma) * edge_lever`` about the ski's long axis (the load
line passes through the loaded edge, Mössner Sec. 5.1).

With ``leg_in_ski`` the ski evaluates ``F`` inside its own step (a ski FMU with
drive 'leg', given ``u`` and ``u'``) and ``F`` comes back as the input
``leg_force``; the body then feels the force of the last communication point,
an explicit coupling on the body's mass instead of the ski's (docs/fmu.md).

Integrated with the classical Runge-Kutta method (RK4) at internal steps no
longer than ``max_internal_step``; inputs are held constant over a step.
"""
from __future__ import annotations

import math

import numpy as np

from .component import (Component, ComponentError, StepRejected, check_knobs, input_, knob_input, knob_parameter,
                        output, parameter)
from .skier_knobs import MAX_INTERNAL_STEP, PARAMETERS, SPEED, TUNABLE, TURN_RADIUS


def load_demand(v: float, r: float, beta: float, alpha: float, g: float) -> tuple[float, float]:
    """(a_L, a_N): lateral and normal load per unit mass, Mössner Eqs. 4.1 and 4.2 divided by m."""
    return v * v / r - g * math.sin(alpha) * math.cos(beta), g * math.cos(alpha)


class SkierComponent(Component):
    """Point-mass skier on a leg spring, leaning into the turn (equations in the module docstring)."""

    model_name = "Skier"
    description = ("Point-mass skier on a leg spring-damper that leans into a turn of given radius and speed "
                   "and loads the binding (Mössner, Eqs. 4.1-4.3, Sec. 4.2.3); input: the binding motion.")
    default_step = 1e-3
    default_stop_time = 2.0
    variables = (
        *(knob_parameter(knob, tunable=knob in TUNABLE) for knob in PARAMETERS[:-1]),
        parameter("start_in_equilibrium", True, description="start with the equilibrium lean and a "
                  "statically compressed leg (else upright with an unloaded leg)"),
        parameter("leg_in_ski", False, description="true: the ski evaluates the leg in its own step (ski FMU "
                  "drive 'leg', fed com_displacement and com_velocity) and the leg force comes back as the "
                  "input leg_force; false: F from the binding motion inputs here"),
        knob_parameter(MAX_INTERNAL_STEP),
        knob_input(SPEED),
        knob_input(TURN_RADIUS),
        input_("binding_displacement", 0.0, "m", "w: binding motion along the load axis, into the snow"),
        input_("binding_velocity", 0.0, "m/s", "w'"),
        input_("leg_force", 0.0, "N", "F from the ski (leg_in_ski)"),
        output("binding_force", 0.0, "N", "F = k (u - w) + c (u' - w'): the load on the binding"),
        output("binding_force_normal", 0.0, "N", "F cos(gamma), normal to the ski base"),
        output("binding_force_lateral", 0.0, "N", "F sin(gamma), across the ski base"),
        output("edging_torque", 0.0, "N.m", "F cos(gamma) edge_lever, about the ski's long axis"),
        output("edge_angle", 0.0, "rad", "theta = phi + gamma"),
        output("lean_angle", 0.0, "rad", "phi, from the slope normal toward the turn centre"),
        output("equilibrium_lean_angle", 0.0, "rad", "phi_eq = atan2(a_L, a_N)"),
        output("track_angle", 0.0, "rad", "beta"),
        output("load_demand", 0.0, "N", "R = m g_e (Mössner, Eq. 4.3)"),
        output("com_displacement", 0.0, "m", "u"),
        output("com_velocity", 0.0, "m/s", "u'"),
        output("track_x", 0.0, "m", "X: track position along the slope's horizontal"),
        output("track_y", 0.0, "m", "Y: track position down the fall line"),
    )

    def __init__(self):
        super().__init__()
        self.y = np.zeros(6)     # u, u', phi, beta, X, Y

    # -- physics --------------------------------------------------------------------
    def _inputs(self) -> tuple[float, float, float, float]:
        p = self.values
        return p["speed"], p["turn_radius"], p["binding_displacement"], p["binding_velocity"]

    def equilibrium(self, beta: float) -> tuple[float, float]:
        """(g_e, phi_eq) at track angle ``beta`` for the current inputs."""
        v, r, _, _ = self._inputs()
        a_l, a_n = load_demand(v, r, beta, self.values["slope_angle"], self.values["gravity"])
        return math.hypot(a_l, a_n), math.atan2(a_l, a_n)

    def leg_force(self, u: float, u_t: float) -> float:
        """F [N]: k (u - w) + c (u' - w'), or the input ``leg_force`` with ``leg_in_ski``."""
        p = self.values
        if p["leg_in_ski"]:
            return p["leg_force"]
        _, _, w, w_t = self._inputs()
        return p["leg_stiffness"] * (u - w) + p["leg_damping"] * (u_t - w_t)

    def rhs(self, y: np.ndarray) -> np.ndarray:
        """Time derivative of the state (module docstring)."""
        p = self.values
        v, r, _, _ = self._inputs()
        u, u_t, phi, beta = y[0], y[1], y[2], y[3]
        g_e, phi_eq = self.equilibrium(beta)
        force = self.leg_force(u, u_t)
        return np.array([u_t,
                         g_e * math.cos(phi - phi_eq) - force / p["mass"],
                         (phi_eq - phi) / p["lean_time_constant"],
                         v / r,
                         v * math.cos(beta),
                         v * math.sin(beta)])

    # -- Component hooks ----------------------------------------------------------------
    def _build(self) -> None:
        p = self.values
        check_knobs(PARAMETERS, p, self.model_name)
        self._check_step_inputs()
        beta = p["initial_track_angle"]
        _, _, w, w_t = self._inputs()
        if p["start_in_equilibrium"]:
            g_e, phi_eq = self.equilibrium(beta)
            self.y = np.array([w + p["mass"] * g_e / p["leg_stiffness"], w_t, phi_eq, beta, 0.0, 0.0])
        else:
            self.y = np.array([w, w_t, 0.0, beta, 0.0, 0.0])

    def _check_step_inputs(self) -> None:
        check_knobs([SPEED, TURN_RADIUS], self.values, self.model_name, StepRejected, "input")
        check_knobs(TUNABLE, self.values, self.model_name, StepRejected, "tunable")

    def _advance(self, dt: float) -> None:
        self._check_step_inputs()
        n = max(1, int(math.ceil(dt / self.values["max_internal_step"] * (1.0 - 1e-12))))
        h = dt / n
        y = self.y.copy()
        for _ in range(n):
            k1 = self.rhs(y)
            k2 = self.rhs(y + 0.5 * h * k1)
            k3 = self.rhs(y + 0.5 * h * k2)
            k4 = self.rhs(y + h * k3)
            y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.all(np.isfinite(y)):
            raise StepRejected(f"{self.model_name}: the state is not finite after the step from "
                               f"t = {self.time!r} s by {dt!r} s")
        self.y = y

    def _update_outputs(self) -> None:
        p = self.values
        u, u_t, phi, beta, x, y = self.y
        g_e, phi_eq = self.equilibrium(beta)
        force = self.leg_force(u, u_t)
        gamma = p["angulation"]
        normal = force * math.cos(gamma)
        p.update(binding_force=force, binding_force_normal=normal, binding_force_lateral=force * math.sin(gamma),
                 edging_torque=normal * p["edge_lever"], edge_angle=phi + gamma, lean_angle=phi,
                 equilibrium_lean_angle=phi_eq, track_angle=beta, load_demand=p["mass"] * g_e,
                 com_displacement=u, com_velocity=u_t, track_x=x, track_y=y)

    def _model_state(self) -> dict[str, np.ndarray]:
        return {"y": self.y.copy()}

    def _set_model_state(self, arrays: dict[str, np.ndarray]) -> None:
        y = np.asarray(arrays.get("y", ()), dtype=float).ravel()
        if y.size != 6:
            raise ComponentError(f"{self.model_name}: the saved state has {y.size} state values, expected 6")
        self.y = y.copy()
