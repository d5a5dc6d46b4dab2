"""The straight_run and traverse experiments of the diagnosis (docs/cases.md; Mössner Sec. 2.5, 2.6).

:class:`FrictionExperiment` wraps a :class:`~analysis.pointmass.runs.PointMassExperiment`
(photocell times of a straight run, Eq. 2.29; positions along a traverse, Eq. 2.30)
for :mod:`analysis.diagnosis`:

- base model: the point mass on its constraint with constant mu and CdA and the
  initial speed v0 (Eq. 2.17-2.22), fitted in the measured quantity (s or m);
- residuals: measured minus model, one series (the photocells or the positions in
  time order); the Jacobian comes from the variational equations (Eq. 2.26-2.28);
- features per residual: time, position, speed and normal force of the model;
- effects (:mod:`.effects`): ``velocity_friction`` (Eq. 2.3), ``reynolds_drag``
  (a drag crisis, Eq. 2.9/2.10: its critical speed is confined to the speeds the
  run covers and started at 25, 50 and 75 % of them) and ``load_friction`` (not
  applicable where the normal force is constant, as on a plane traverse);
- a trial point outside the model's domain (the skier stops before a photocell,
  leaves the snow on a crest) makes the optimizer step back (non-finite residuals);
  at a fit's start it is a :class:`~analysis.fitting.FitError` naming the reason.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..cases import Case
from ..diagnosis import Effect, register_effect, register_experiment
from ..diagnosis.experiment import Experiment
from ..fitting import FitError, FitResult
from .effects import EFFECTS, PointMassEffect
from .runs import PointMassExperiment, experiment_from_case
from .model import PointMassModel
from .solvers import ModelDomainError

CRISIS_GRID = 25          # critical speeds of the grid that starts a crisis fit (about a third of its width apart)
MEASURED = {"straight_run": "time at the photocells", "traverse": "position along the traverse"}


class FrictionExperiment(Experiment):
    """A straight run or a traverse as the diagnosis sees it (see the module docstring)."""

    series_name = "run"
    order_feature = "time"
    effect_class = PointMassEffect
    method = "dogbox"          # copes with the active bounds of nested effects (docs/friction.md)
    max_nfev = 80             # a crisis crawling along a flat valley stops here (that start fails)
    tolerance = 1e-7           # ftol, xtol, gtol: the misfit to 1e-7 relative (LR to well below 0.01)
    FEATURE_UNITS = {"time": "s", "position": "m", "speed": "m/s", "normal_force": "N"}
    #: integrator tolerance of the fitted model: 1e-8 moves the photocell times of the synthetic runs by
    #: 3e-8 s (0.0003 of the 0.1 ms timing noise) against 1e-9 and halves the cost of a fit
    rtol = 1e-8
    #: times and positions integrate a missing force twice: the residuals' second differences follow it
    #: locally (analysis.diagnosis.structure)
    local_order = 2

    def __init__(self, pm: PointMassExperiment):
        super().__init__(sigma=pm.sigma, title=pm.title, source=pm.source)
        if pm.kind not in MEASURED:
            raise ValueError(f"{pm.source or pm.kind}: the diagnosis handles {sorted(MEASURED)}, not {pm.kind}")
        self.pm = pm
        self.kind = pm.kind
        self.unit = pm.unit
        self.measured = MEASURED[pm.kind]
        self._models: dict[tuple, PointMassModel] = {}
        self._cache: tuple | None = None
        self._in_fit = 0
        self._domain_error: str | None = None

    @classmethod
    def from_case(cls, case: Case) -> "FrictionExperiment":
        return cls(experiment_from_case(case))

    # -- the model -------------------------------------------------------------------------
    def model(self, effects: Sequence[Effect] = ()) -> PointMassModel:
        """The point-mass model of the base plus ``effects`` (built once per combination)."""
        key = tuple(e.id for e in effects)
        model = self._models.get(key)
        if model is None:
            model = self._models[key] = self.pm.model(effects=list(effects))
        return model

    def speed_span(self) -> tuple[float, float]:
        """(lowest, highest) speed the data cover [m/s], from the data alone: mean speeds between
        photocells (straight run) or over 0.5 s windows (traverse), and the start speed estimate."""
        pm = self.pm
        if pm.kind == "straight_run":
            s = np.concatenate([[0.0], pm.arc_lengths])
            t = np.concatenate([[0.0], pm.times])
        else:
            t, s = pm.times, pm.positions
            step = max(1, int(np.searchsorted(t, t[0] + 0.5)))
            t, s = t[::step], s[::step]
        v = np.diff(s) / np.diff(t)
        v0 = max(float(pm.v0_start()), 0.0)
        return min(v0, float(np.min(v))), max(v0, float(np.max(v)))

    def physical_range(self, effect, name, values=None):
        """A drag crisis lies within the speeds the run covers (:meth:`speed_span`); else the declared range."""
        if name == "v_crit":
            return self.speed_span()
        return super().physical_range(effect, name, values)

    def _crisis_range(self):
        law = self.model([EFFECTS["reynolds_drag"]]).drag
        return law.speed_range(*self.speed_span())

    def base_parameters(self):
        return self.model(()).with_parameters()

    def parameters(self, effects, start=None):
        """Base and effect parameters; a critical speed is confined to the speeds the run covers."""
        params = super().parameters(effects, start)
        if any(p.name == "v_crit" for p in params):
            bounds, _ = self._crisis_range()
            if "v_crit" in bounds:
                lo, hi = bounds["v_crit"]
                params = [p if p.name != "v_crit" else
                          type(p)(p.name, min(max(p.start, lo), hi), lo, hi, p.unit, p.description) for p in params]
        return params

    def effect_starts(self, effect, values=None, effects=()):
        """A crisis: start at the (at most two) critical speeds of a grid across the run's speed range
        where the linearized drop in misfit has its largest local maxima (the score of the drop f at f = 0 with the current model's
        parameters projected out: one sensitivity solve per speed, no fits)."""
        if "v_crit" not in effect.parameter_names:
            return effect.start_dicts()
        bounds, starts = self._crisis_range()
        own = {p.name: p.start for p in effect.parameters}
        if not starts or values is None:
            return [{**own, **s} for s in starts] or effect.start_dicts()
        chain = list(effects) + [effect]
        names = [p.name for p in self.parameters(chain)]
        current = [n for n in names if n not in own]
        lo, hi = bounds["v_crit"]
        scored = []
        for v in np.linspace(lo, hi, CRISIS_GRID):
            point = {**values, "drag_drop": 0.0, "v_crit": float(v)}
            try:
                r = self.residuals(point, chain)
                J = self.jacobian(point, chain, current + ["drag_drop"], r0=r)
            except ModelDomainError:
                continue
            q, _ = np.linalg.qr(J[:, :-1])
            a = J[:, -1] - q @ (q.T @ J[:, -1])
            aa = float(a @ a)
            if not aa > 0:
                continue
            step = -float(a @ r) / aa                    # the linearized drop f
            scored.append((max(step, 0.0) ** 2 * aa, float(v), step))
        gain = [g for g, _, _ in scored]
        peaks = [scored[i] for i in range(len(scored))          # local maxima of the score over the grid
                 if (i == 0 or gain[i] >= gain[i - 1]) and (i == len(scored) - 1 or gain[i] >= gain[i + 1])]
        peaks.sort(reverse=True)
        out = [{"drag_drop": float(np.clip(step, 0.02, 0.9)), "v_crit": v} for _, v, step in peaks[:2]]
        return out or [{**own, **s} for s in starts]

    def applicable(self, effect) -> str | None:
        reason = super().applicable(effect)
        if reason is not None:
            return reason
        if "v_crit" in effect.parameter_names and not self._crisis_range()[0]:
            lo, hi = self.speed_span()
            return (f"{effect.id} needs a run through a range of speeds: this one covers {lo:.3g}-{hi:.3g} m/s, "
                    "too little for a crisis of width 1 m/s with 2 widths on each side")
        return None

    def constant_normal_force(self) -> bool:
        """Is the normal force the same all along the run at every speed it covers (a plane traverse)?"""
        geo = self.pm.geometry
        lo, hi = self.speed_span()
        q_end = float(self.pm.photocell_x[-1]) if self.pm.kind == "straight_run" else 1.0
        n = [geo.local(q, v, self.pm.g)[5] for q in np.linspace(geo.q_start, q_end, 7) for v in (lo, hi)]
        return float(np.ptp(n)) <= 1e-9 * abs(float(np.mean(n)))

    # -- the protocol ---------------------------------------------------------------------
    @property
    def groups(self) -> np.ndarray:
        return np.zeros(self.pm.data.size, dtype=int)

    def _vector(self, model: PointMassModel, values: Mapping[str, float]) -> np.ndarray:
        return np.array([float(values[n]) for n in model.names])

    def _evaluate(self, values, effects):
        """(residuals, d residuals / d parameters in model order, model) at ``values``, cached."""
        model = self.model(effects)
        p = self._vector(model, values)
        key = (tuple(e.id for e in effects), p.tobytes())
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1], self._cache[2], model
        try:
            pred, jac, _ = self.pm.predict(model, p, True, self.rtol)
        except ModelDomainError as exc:
            if not self._in_fit:
                raise
            self._domain_error = str(exc)
            return np.full(self.pm.data.size, np.nan), None, model
        r, J = self.pm.data - pred, -np.asarray(jac)
        self._cache = (key, r, J)
        return r, J, model

    def residuals(self, values, effects) -> np.ndarray:
        """Measured minus model [s or m]; raises ModelDomainError outside a fit where the model
        cannot produce the data, steps back (NaN) inside one."""
        return self._evaluate(values, effects)[0].copy()

    def analytic_jacobian(self, values, effects, names) -> dict[str, np.ndarray]:
        _, J, model = self._evaluate(values, effects)
        if J is None:
            return {}
        return {n: J[:, model.names.index(n)] for n in names if n in model.names}

    def fit(self, effects=(), *, start=None, starts=(), fixed=None, weights=None) -> FitResult:
        """The engine's least squares (dogbox, analytic Jacobian); a domain error at the start values
        is a FitError naming it."""
        self._in_fit += 1
        self._domain_error = None
        try:
            return super().fit(effects, start=start, starts=starts, fixed=fixed, weights=weights)
        except FitError as exc:
            if self._domain_error:
                raise FitError(f"{self.describe()}: {self._domain_error}") from None
            raise FitError(f"{self.describe()}: {exc}") from None
        finally:
            self._in_fit -= 1

    def features(self, values, effects) -> dict[str, np.ndarray]:
        model = self.model(effects)
        return self.pm.features(model, self._vector(model, values))

    def simulate(self, values, effects, noise) -> "FrictionExperiment":
        """The model's times or positions at ``values`` plus ``noise`` as a new experiment."""
        model = self.model(effects)
        pred = self.pm.predict(model, self._vector(model, values), False, self.rtol)[0]
        return FrictionExperiment(self.pm.with_data(pred + np.asarray(noise, dtype=float)))

    def group_label(self, group) -> str:
        return "photocells" if self.kind == "straight_run" else "positions"

    def describe(self) -> str:
        return f"{self.kind} '{self.title or self.source}'"

    # -- confounded pairs ---------------------------------------------------------------------
    SEPARATION_SPEED = (1.0, 40.0)   # plausible speeds of a skier [m/s] for the extrapolation
    SEPARATION_HOLD = 10.0           # s: the longest a run is asked to hold a speed (else the shortest hold)

    def deceleration(self, fit, speeds) -> np.ndarray:
        """(friction + drag) / m [m/s^2] of a fitted model at ``speeds``, at the load of the run's start
        (Eq. 2.17: the along-track deceleration other than gravity's)."""
        model = self.model(fit.effect_objects)
        p = self._vector(model, fit.values)
        q = float(self.pm.geometry.q_start)
        return np.array([sum(model.forces(0.0, 0.0, q, float(v), p)[1:3]) / model.mass for v in speeds])

    def separating_measurement(self, current, a, b, sigma, level=3.0) -> dict | None:
        """Where the two fitted alternatives ``a`` and ``b`` part: their decelerations against speed over
        plausible speeds (1-40 m/s), and how long a run must hold a speed v for the difference Δa to move
        the measured quantity by ``level`` sigma.  Holding v for T seconds the positions drift apart by
        Δs = Δa T^2 / 2 (a traverse measures s: T = sqrt(2 level sigma / Δa)), the photocell times by
        Δs / v (T = sqrt(2 level sigma v / Δa))."""
        from .effects import EFFECTS as OWN
        if any(not x.effects or getattr(OWN.get(x.effects[-1]), "signature", None) != "speed" for x in (a, b)):
            return None            # only effects of speed extrapolate along speed
        lo, hi = self.speed_span()
        vmin, vmax = self.SEPARATION_SPEED
        grid = np.linspace(max(vmin, 0.5 * lo), min(vmax, max(1.5 * hi, hi + 5.0)), 161)
        da, db = self.deceleration(a, grid), self.deceleration(b, grid)
        inside = (grid >= lo) & (grid <= hi)
        # both models fit the measured run: a constant offset of their decelerations over the measured speeds
        # is what their other parameters (mu, v0) absorb; what parts them is the difference beyond it
        offset = float(np.mean((da - db)[inside])) if inside.any() else 0.0
        gap = np.abs(da - db - offset)
        factor = grid if self.kind == "straight_run" else np.ones_like(grid)
        with np.errstate(divide="ignore"):
            hold = np.where(gap > 0, np.sqrt(2.0 * level * sigma * factor / np.where(gap > 0, gap, 1.0)), np.inf)
        outside = ~inside
        what = "photocell times" if self.kind == "straight_run" else "positions"
        thr = f"{level:g} sigma = {level * sigma:.3g} {self.unit}"
        t_in = float(np.min(hold[inside])) if inside.any() else np.inf
        v_in = float(grid[inside][np.argmin(hold[inside])]) if inside.any() else np.nan
        ida = [x.effects[-1] if x.effects else "base" for x in (a, b)]
        if not outside.any() or not np.isfinite(np.min(hold[outside])):
            return None
        out_idx = np.flatnonzero(outside)
        short = out_idx[hold[out_idx] <= self.SEPARATION_HOLD]
        if short.size:     # the speed nearest to the measured ones that a run can hold long enough
            j = int(short[np.argmin(np.minimum(np.abs(grid[short] - lo), np.abs(grid[short] - hi)))])
        else:
            j = int(out_idx[np.argmin(hold[out_idx])])
        v, T = float(grid[j]), float(hold[j])
        side = "above" if v > hi else "below"
        text = (f"a run that holds about {v:.3g} m/s ({side} the {lo:.3g}-{hi:.3g} m/s measured) for {T:.2g} s "
                f"separates {ida[0]} from {ida[1]} at {level:g} sigma: there the fitted models' decelerations by "
                f"friction and drag differ by {gap[j]:.2g} m/s^2 more than over the measured speeds, "
                f"which moves the {what} apart by {thr} after {T:.2g} s")
        return {"text": text, "feature": "speed", "unit": "m/s", "at": v, "duration": T, "level": level,
                "data_range": [lo, hi], "difference": float(gap[j]), "difference_unit": "m/s^2",
                "duration_within_data": t_in if np.isfinite(t_in) else None,
                "speed_within_data": v_in if np.isfinite(t_in) else None,
                "method": "fitted decelerations against speed, held speed",
                "curves": {"x": grid, "a": da, "b": db + offset, "xlabel": "speed [m/s]",
                           "gap": gap, "needed": 2.0 * level * sigma * factor / self.SEPARATION_HOLD ** 2,
                           "gap_label": "|Δ deceleration| beyond the measured offset [m/s^2]",
                           "needed_label": f"needed for {level:g} sigma in a {self.SEPARATION_HOLD:g} s hold",
                           "ylabel": "deceleration by friction and drag [m/s^2]", "threshold": None}}

    # -- pictures ---------------------------------------------------------------------------
    def plot_data(self, fig, fits) -> bool:
        """Speed along the run (the data's mean speeds as dots) and the effective friction
        coefficient and drag area against speed, for every fit."""
        ax0, ax1, ax2 = fig.subplots(1, 3)
        pm = self.pm
        styles = ["--", "-", ":", "-."]
        if pm.kind == "straight_run":
            s = np.concatenate([[0.0], pm.arc_lengths])
            t = np.concatenate([[0.0], pm.times])
        else:
            step = max(1, int(np.searchsorted(pm.times, pm.times[0] + 0.5)))
            t, s = pm.times[::step], pm.positions[::step]
        ax0.plot(0.5 * (t[1:] + t[:-1]), np.diff(s) / np.diff(t), "ko", ms=3, label="data (mean speeds)")
        for j, fit in enumerate(fits):
            model = self.model(fit.effect_objects)
            p = self._vector(model, fit.values)
            try:
                traj = pm.simulate(model, p, sensitivities=False)
            except ModelDomainError:
                continue
            tt = np.linspace(0.0, min(float(t[-1]), float(traj.t_final)), 200)   # the model may stop a hair earlier
            y = traj.state(tt)
            ax0.plot(tt, y[1], styles[j % 4], color=f"C{j}", lw=1, label=fit.label)
            v = np.linspace(max(float(np.min(y[1])), 0.1), float(np.max(y[1])), 100)
            mu, cda = [], []
            for vi in v:
                _, _, _, m, c, _ = model.forces(0.0, 0.0, float(pm.geometry.q_start), float(vi), p)
                mu.append(m)
                cda.append(c)
            ax1.plot(v, mu, styles[j % 4], color=f"C{j}", lw=1)
            ax2.plot(v, cda, styles[j % 4], color=f"C{j}", lw=1)
        ax0.set_xlabel("time [s]")
        ax0.set_ylabel("speed [m/s]")
        ax0.legend(fontsize=6)
        ax0.set_title("speed", fontsize=9)
        ax1.set_xlabel("speed [m/s]")
        ax1.set_ylabel("effective mu (at the start's load)")
        ax1.set_title("friction", fontsize=9)
        ax2.set_xlabel("speed [m/s]")
        ax2.set_ylabel("effective CdA [m^2]")
        ax2.set_title("drag area", fontsize=9)
        return True


def register() -> None:
    register_experiment("straight_run", FrictionExperiment.from_case)
    register_experiment("traverse", FrictionExperiment.from_case)
    for effect in EFFECTS.values():
        register_effect(effect, replace=True)


register()
