"""The ski_load experiment of the diagnosis: a ski pressed into snow by known loads (Mössner ch. 5, 6.5, 6.7).

Every residual evaluation runs the real flexible ski (:class:`~exudyn_models.beam.SkiSystem`,
ANCF elements on the snow foundation) through the case's load steps in their
order, with the edge angle prescribed at the binding, and reads the
penetration of the running surface at the loaded edge (e at y = -w for a
positive edge angle, Eq. 5.7) at the measured stations.  The residual is the
measured minus the model penetration [m].  Laws with memory keep the snow's
deformation from one step to the next (``foundation.commit`` after each
converged step): a falling load is an unloading.

The edging torque Mx is not fitted: the model holds the edge angle and Mx is
its reaction (exudyn_models.beam.loads); the case's Mx is compared with it as a
check in the report.

Base model: elastic snow p = k e (Eq. 5.6), k fitted.  Effects (:mod:`.effects`):
``nonlinear_snow`` (p = a + b e with b = k, abstract 6.5), ``hypoplastic_snow``
(unloading stiffer than loading by a fitted ratio, the snow keeps its
deformation, abstract 6.7) and ``stiffness_scale`` (EI and GJ times a fitted factor).

Numerics: the fitted model uses ``elements`` beam elements (24 by default: the
penetration of a 64-element ski is matched to 0.02 mm rms at 15 deg, 0.01 mm
flat); a flat ski (edge 0) is the planar ANCFCable2D ski.  A load step whose
Newton iteration fails is approached by halving the load increment (up to
MAX_BISECTIONS times), the snow's memory committed after each sub-step.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass
from typing import Mapping, Sequence

import exudyn as exu
import numpy as np

from analysis.cases import Case, CaseError
from analysis.constants import G
from analysis.diagnosis import apply_effects, register_effect, register_experiment
from analysis.diagnosis.experiment import Experiment
from analysis.fitting import Parameter

from ..beam import BootLoad, SkiSystem
from ..beam.loads import BOOT_HALF_LENGTH
from ..ski import Ski
from ..snow import ElasticSnow
from ..solvers import ConvergenceError, solve_static
# the effect library, also reachable from here (the experiment registers it below)
from .effects import (EFFECTS, HYPOPLASTIC_SNOW, NONLINEAR_SNOW, STIFFNESS_SCALE, SkiLoadEffect,
                      SkiLoadModel)

MAX_BISECTIONS = 5
STRIPS = 96                # width strips of laws with memory (0.01 mm from the exact width integral at 20 deg)
DEFAULT_ELEMENTS = 24
BINDING_REGION = 2 * BOOT_HALF_LENGTH   # m: the binding and boot region (binding_proximity falls to 1/e there)
MESH_REFINEMENT = 2        # the mesh error of a fit is measured against this many times the elements


@dataclass(frozen=True)
class LoadStep:
    load: int
    Fz: float
    Mx: float
    My: float


class SkiLoadExperiment(Experiment):
    """A ski on snow under the load steps ``loads``; ``penetration`` maps a load id to (x, e) [m]."""

    kind = "ski_load"
    measured = "penetration of the running surface at the loaded edge"
    unit = "m"
    series_name = "load step"
    order_feature = "x"
    effect_class = SkiLoadEffect
    diff_step = 1e-3
    tolerance = 1e-7

    def __init__(self, ski: Ski, loads: Sequence[LoadStep], penetration: Mapping[int, tuple], *,
                 edge_deg: float = 0.0, sigma: float | None = None, elements: int = DEFAULT_ELEMENTS,
                 title: str = "", source: str = ""):
        super().__init__(sigma=sigma, title=title, source=source)
        if not 0.0 <= edge_deg < 80.0:
            raise ValueError(f"{source or 'ski_load'}: edge_deg must lie in [0, 80), got {edge_deg}")
        self.ski = ski
        self.edge_deg = float(edge_deg)
        self.edge_angle = math.radians(edge_deg)
        self.planar = edge_deg == 0.0
        self.elements = int(elements)
        # the mesh's own error in penetration (docs/diagnosis.md, Numerics): 24 elements match a 64-element
        # ski to 0.02 mm rms, 12 elements to 0.1 mm; a second effect must gain more than that.  The
        # diagnosis measures it for the case (numerical_error); this is the fallback
        self.model_error = 2e-5 if self.elements >= 24 else 1e-4
        self._mesh_errors: dict = {}
        self.steps = list(loads)
        self.measured_at: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for step in self.steps:
            if step.load in penetration:
                x, e = (np.asarray(a, dtype=float) for a in penetration[step.load])
                order = np.argsort(x, kind="stable")
                self.measured_at[step.load] = (x[order], e[order])
        self.measured_loads = [s.load for s in self.steps if s.load in self.measured_at]
        self._groups = np.concatenate([np.full(self.measured_at[l][0].size, l) for l in self.measured_loads])
        self.data = np.concatenate([self.measured_at[l][1] for l in self.measured_loads])
        peak, self.unloading_flags = 0.0, {}
        for s in self.steps:
            self.unloading_flags[s.load] = s.Fz < peak - 1e-9
            peak = max(peak, s.Fz)
        self.has_unloading = any(self.unloading_flags.values())
        self._systems: OrderedDict = OrderedDict()
        self._warm: dict = {}
        self._last_good: np.ndarray | None = None
        self.failed_solves = 0

    # -- construction from a case ------------------------------------------------------
    @classmethod
    def from_case(cls, case: Case, *, elements: int = DEFAULT_ELEMENTS) -> "SkiLoadExperiment":
        ski_t, loads_t, pen_t = case.table("ski"), case.table("loads"), case.table("penetration")
        try:
            ski = Ski.from_table(ski_t, name=case.title or "ski")
        except ValueError as exc:
            raise CaseError(str(exc), path=ski_t.path) from None
        steps, seen = [], {}
        for i, load in enumerate(loads_t["load"]):
            load = int(load)
            if load in seen:
                raise loads_t.error(f"load step {load} appears twice (first in line {loads_t.line_of(seen[load])})",
                                    i, "load")
            seen[load] = i
            Fz = float(loads_t["Fz"][i])
            if Fz < 0:
                raise loads_t.error(f"Fz must be >= 0 N (into the snow), got {Fz}", i, "Fz")
            steps.append(LoadStep(load, Fz, float(loads_t["Mx"][i]), float(loads_t["My"][i])))
        pen: dict[int, tuple[list, list]] = {}
        for i, load in enumerate(pen_t["load"]):
            load = int(load)
            if load not in seen:
                raise pen_t.error(f"load step {load} is not in the loads table {loads_t.path.name}", i, "load")
            x = float(pen_t["x"][i])
            if not ski.x_tail <= x <= ski.x_shovel:
                raise pen_t.error(f"x = {x} m lies outside the ski [{ski.x_tail}, {ski.x_shovel}]", i, "x")
            xs, es = pen.setdefault(load, ([], []))
            if x in xs:
                raise pen_t.error(f"x = {x} m is measured twice in load step {load}", i, "x")
            xs.append(x)
            es.append(float(pen_t["e"][i]))
        if not pen:
            raise CaseError("the penetration table holds no measurements", path=pen_t.path)
        return cls(ski, steps, pen, edge_deg=float(case.known["edge_deg"]), sigma=case.noise.get("sigma_e"),
                   elements=elements, title=case.title, source=str(case.folder))

    def split_halves(self):
        """The ski in front of and behind the binding (x > 0 and x <= 0), each its own experiment with every
        load step: the snow law and the ski's stiffness scale are the same under both
        (:mod:`analysis.diagnosis.suspicion`, the ``split`` check)."""
        parts = []
        starts = np.cumsum([0] + [self.measured_at[l][0].size for l in self.measured_loads])
        for name, keep in (("front", lambda x: x > 0.0), ("rear", lambda x: x <= 0.0)):
            pen, index = {}, []
            for load, start in zip(self.measured_loads, starts):
                x, e = self.measured_at[load]
                if keep(x).sum() >= 3:
                    pen[load] = (x[keep(x)], e[keep(x)])
                    index.append(start + np.flatnonzero(keep(x)))
            if len(pen) < 2:
                return None
            part = SkiLoadExperiment(self.ski, self.steps, pen, edge_deg=self.edge_deg, sigma=self.sigma,
                                     elements=self.elements, title=f"{self.title} ({name})", source=self.source)
            part.parent_index = np.concatenate(index)      # its components among this experiment's
            parts.append(part)
        return ("the ski in front of and behind the binding (x > 0 and x <= 0)", *parts)

    # -- the model ---------------------------------------------------------------------
    def k_start(self) -> float:
        """k from the heaviest measured step: the load over the integral of the measured
        penetration's line load for k = 1 (flat: 2 w e; edged: the triangle e^2 / (2 tan phi))."""
        best = max(self.measured_loads, key=lambda l: next(s.Fz for s in self.steps if s.load == l))
        x, e = self.measured_at[best]
        step = next(s for s in self.steps if s.load == best)
        w = self.ski.interpolate("half_width", x)
        ep = np.maximum(e, 0.0)
        if self.planar:
            line = 2 * w * ep
        else:
            t = math.tan(self.edge_angle)
            line = np.where(ep < 2 * w * t, ep ** 2 / (2 * t), 2 * w * (ep - w * t))
        integral = float(np.trapezoid(line, x)) if x.size > 1 else 0.0
        load = step.Fz + self.ski.mass * G * math.cos(self.edge_angle)
        k = load / integral if integral > 0 else 1e7
        return float(np.clip(k, 2e5, 5e10))

    def base_parameters(self) -> list[Parameter]:
        return [Parameter("k", self.k_start(), 1e5, 1e11, "N/m^3", "snow stiffness of p = k e (Eq. 5.6)")]

    def model(self, values, effects) -> SkiLoadModel:
        """The base model (elastic snow of stiffness k) with ``effects`` applied at ``values``."""
        return apply_effects(effects, SkiLoadModel(k=float(values["k"])), values)

    def system(self, model: SkiLoadModel) -> SkiSystem:
        """The Exudyn system of the (scaled) ski, built once per stiffness and kept (a few)."""
        key = round(model.stiffness_scale, 12)
        system = self._systems.get(key)
        if system is None:
            ski = self.ski if key == 1.0 else self.ski.scaled(EI=key, GJ=key)
            system = SkiSystem(ski, ElasticSnow(model.k), elements=self.elements, planar=self.planar, strips=STRIPS)
            self._systems[key] = system
            while len(self._systems) > 4:
                self._systems.popitem(last=False)
        else:
            self._systems.move_to_end(key)
        return system

    def path(self, values, effects, *, stations: Mapping[int, np.ndarray] | None = None,
             torques: bool = False) -> list[dict]:
        """Run the load steps in order; per step the edge penetration at ``stations`` (default: the
        measured x) and, with ``torques``, the binding reactions.  Exudyn's console messages of
        failed Newton attempts (retried here) are silenced."""
        before = exu.config.printToConsole
        exu.config.printToConsole = False
        try:
            return self._path(values, effects, stations, torques)
        finally:
            exu.config.printToConsole = before

    def _path(self, values, effects, stations, torques) -> list[dict]:
        model = self.model(values, effects)
        system = self.system(model)
        system.set_snow(model.snow_law())
        memory = system.snow.has_memory
        key = (round(model.stiffness_scale, 12), memory)
        out, q, F_prev, My_prev = [], None, 0.0, 0.0
        for i, step in enumerate(self.steps):
            sol = self._solve(system, step, F_prev, My_prev, q, self._warm.get((key, i)), memory)
            q = sol.q
            self._warm[(key, i)] = q.copy()
            row = {"load": step.load}
            x = (stations or {}).get(step.load, self.measured_at.get(step.load, (None,))[0])
            if x is not None:
                row["x"], row["e"] = x, self._edge_penetration(system, sol.q_abs, x)
            if torques:
                row["torques"] = dict(sol.binding_torques)
            if memory:
                system.foundation.commit(sol.q_abs)
            out.append(row)
            F_prev, My_prev = step.Fz, step.My
        return out

    def _solve(self, system, step, F0, My0, q0, warm, memory, depth: int = 0):
        """Solve ``step`` starting from the converged state ``q0`` at the loads (F0, My0) (None:
        undisturbed, the rigid guess); ``warm`` is tried first.  On failure the increment is
        halved (the memory committed at the half step) up to MAX_BISECTIONS times."""
        guesses = ([warm] if warm is not None else []) + [q0]
        for guess in guesses:
            try:
                return solve_static(system, BootLoad(step.Fz, step.My), self.edge_angle, initial=guess)
            except ConvergenceError as exc:
                failure = exc
        if depth >= MAX_BISECTIONS:
            raise ConvergenceError(f"{failure} (also after {depth} halvings of the load increment)")
        mid = LoadStep(step.load, 0.5 * (F0 + step.Fz), step.Mx, 0.5 * (My0 + step.My))
        half = self._solve(system, mid, F0, My0, q0, None, memory, depth + 1)
        if memory:
            system.foundation.commit(half.q_abs)
        return self._solve(system, step, mid.Fz, mid.My, half.q, None, memory, depth + 1)

    def _edge_penetration(self, system: SkiSystem, q_abs: np.ndarray, x: np.ndarray) -> np.ndarray:
        maps = system.element.point_maps(system.mesh, np.asarray(x, dtype=float))
        s = system.foundation.surface(q_abs, maps)
        side = -1.0 if self.edge_angle >= 0 else 1.0
        return s.e0 - s.t * side * s.w

    # -- the protocol ---------------------------------------------------------------------
    @property
    def groups(self) -> np.ndarray:
        return self._groups

    def predict(self, values, effects) -> np.ndarray:
        rows = {r["load"]: r for r in self.path(values, effects)}
        return np.concatenate([rows[l]["e"] for l in self.measured_loads])

    def residuals(self, values, effects) -> np.ndarray:
        """Measured minus model penetration [m].  A load path that does not converge even with
        bisected steps gives a large residual (100 x the last good misfit) so that the optimizer
        steps back; the very first evaluation raises instead."""
        try:
            r = self.data - self.predict(values, effects)
        except ConvergenceError:
            self.failed_solves += 1
            if self._last_good is None:
                raise
            return 100.0 * (np.abs(self._last_good) + (self.sigma or 1e-3))
        self._last_good = r
        return r

    def numerical_error(self, values, effects) -> float:
        """The mesh's error in penetration at the fit ``values`` of base + ``effects`` [m]: twice the rms
        difference from the same model on MESH_REFINEMENT times as many elements (a mesh whose error falls
        at least like the element length h changes by at least half its error when h is halved).  The
        declared ``model_error`` when the finer mesh does not converge."""
        key = (tuple(e.id for e in effects), tuple(sorted((k, round(float(v), 12)) for k, v in values.items())))
        if key not in self._mesh_errors:
            fine = SkiLoadExperiment(self.ski, self.steps, self.measured_at, edge_deg=self.edge_deg,
                                     elements=MESH_REFINEMENT * self.elements)
            try:
                d = self.predict(values, effects) - fine.predict(values, effects)
                self._mesh_errors[key] = 2.0 * float(np.sqrt(np.mean(d ** 2)))
            except ConvergenceError:
                self._mesh_errors[key] = float(self.model_error)
        return self._mesh_errors[key]

    def features(self, values, effects) -> dict[str, np.ndarray]:
        """Where and how each penetration was measured (the structure report's candidates,
        analysis/diagnosis/structure.py): x [m], position along the ski, the distance from the binding
        |x| [m] and the closeness to it exp(-(x / BINDING_REGION)^2) (a cause under the binding, such as a
        binding plate, leaves a residual concentrated there), load step, Fz [N], the model's
        penetration [m] at ``values`` (not the measured one: a feature that carries the noise would
        correlate with any residual) and whether the step unloads."""
        x = np.concatenate([self.measured_at[l][0] for l in self.measured_loads])
        step_of = {s.load: i for i, s in enumerate(self.steps)}
        Fz = {s.load: s.Fz for s in self.steps}
        g = self._groups
        return {"x": x, "position": (x - self.ski.x_tail) / self.ski.length, "binding_distance": np.abs(x),
                "binding_proximity": np.exp(-(x / BINDING_REGION) ** 2),
                "load_step": np.array([step_of[l] for l in g], dtype=float),
                "Fz": np.array([Fz[l] for l in g]), "penetration": self.predict(values, effects),
                "unloading": np.array([float(self.unloading_flags[l]) for l in g])}

    FEATURE_UNITS = {"x": "m", "position": "-", "binding_distance": "m", "binding_proximity": "-", "load_step": "", "Fz": "N", "penetration": "m", "unloading": ""}

    def simulate(self, values, effects, noise) -> "SkiLoadExperiment":
        e = self.predict(values, effects) + np.asarray(noise, dtype=float)
        pen, i = {}, 0
        for l in self.measured_loads:
            x = self.measured_at[l][0]
            pen[l] = (x, e[i:i + x.size])
            i += x.size
        return SkiLoadExperiment(self.ski, self.steps, pen, edge_deg=self.edge_deg, sigma=self.sigma,
                                 elements=self.elements, title=f"{self.title} (simulated)", source=self.source)

    def group_label(self, group) -> str:
        return f"load step {group}"

    def checks(self, values, effects) -> list[dict]:
        """The case's edging torque Mx against the model's reaction at the prescribed edge angle."""
        if self.planar:
            return []
        try:
            rows = self.path(values, effects, torques=True)
        except ConvergenceError as exc:
            return [{"check": "Mx", "error": str(exc)}]
        out = []
        for step, row in zip(self.steps, rows):
            out.append({"load": step.load, "Fz": step.Fz, "Mx_case": step.Mx,
                        "Mx_model": row["torques"]["Mx"]})
        return out

    def describe(self) -> str:
        return f"ski_load '{self.title or self.source}' (edge {self.edge_deg:g} deg, {len(self.steps)} load steps)"

    def plot_data(self, fig, fits) -> bool:
        """Measured penetration per load step with the model profiles of ``fits``."""
        loads = self.measured_loads
        ncol = min(4, len(loads))
        nrow = int(math.ceil(len(loads) / ncol))
        axes = np.atleast_1d(fig.subplots(nrow, ncol, sharex=True, sharey=True)).ravel()
        xs = np.concatenate([self.measured_at[l][0] for l in loads])
        dense = np.linspace(max(self.ski.x_tail, xs.min() - 0.05), min(self.ski.x_shovel, xs.max() + 0.05), 121)
        curves = []
        for fit in fits:
            try:
                rows = self.path(fit.values, fit.effect_objects, stations={l: dense for l in loads})
                curves.append({r["load"]: r["e"] for r in rows if "e" in r})
            except ConvergenceError:
                curves.append({})
        fz = {s.load: s.Fz for s in self.steps}
        for ax, l in zip(axes, loads):
            x, e = self.measured_at[l]
            ax.plot(x, e * 1e3, "k.", ms=4, label="measured")
            for j, (fit, c) in enumerate(zip(fits, curves)):
                if l in c:
                    ax.plot(dense, c[l] * 1e3, ["--", "-", ":", "-."][j % 4], color=f"C{j}", lw=1,
                            label=fit.label)
            ax.axhline(0, color="0.7", lw=0.5)
            ax.set_title(f"step {l}: Fz = {fz[l]:.0f} N" + (" (unloading)" if self.unloading_flags[l] else ""),
                         fontsize=8)
        for ax in axes[len(loads):]:
            ax.axis("off")
        axes[0].legend(fontsize=6)
        fig.supxlabel("x along the ski [m]", fontsize=8)
        fig.supylabel("edge penetration e [mm]", fontsize=8)
        return True


def register() -> None:
    register_experiment("ski_load", SkiLoadExperiment.from_case)
    for effect in EFFECTS.values():
        register_effect(effect, replace=True)


register()
