"""The master's convergence study: a two-mass oscillator split across two FMUs, against its closed form.

Monolithic system (masses ``m1``, ``m2``; spring-dampers ``k1, c1`` from
ground to mass 1 and ``k2, c2`` from mass 1 to mass 2)::

    m1 x1'' = -k1 x1 - c1 x1' + k2 (x2 - x1) + c2 (x2' - x1')
    m2 x2'' = -k2 (x2 - x1) - c2 (x2' - x1')

Its solution is ``z(t) = expm(A t) z0`` with ``z = (x1, x2, x1', x2')``: the
closed-form reference, independent of Exudyn and of the master.  Split:
FMU ``a`` (mass 1 on ``k1, c1``, input ``force``) and FMU ``b`` (mass 2 on
``k2, c2`` to a moving base), coupled by ``b.spring_force -> a.force`` and
``a.position/velocity -> b.base_position/velocity`` (both are
``SkisnowMassSpring``).  The error of the co-simulation against the closed
form falls with the communication step ``H`` at first order for constant
extrapolation and at second order for linear extrapolation.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.linalg import expm

from .master import CoSimResult, CoSimulation, Connection, Slave

DEFAULTS = dict(m1=1.0, m2=0.5, k1=100.0, k2=50.0, c1=0.2, c2=0.1, x1=0.1, x2=0.0)


def two_mass_reference(times, m1, m2, k1, k2, c1, c2, x1, x2) -> np.ndarray:
    """Closed-form positions ``(x1, x2)`` at ``times``, shape (n, 2), starting at rest from ``x1, x2``."""
    a = np.array([[0.0, 0.0, 1.0, 0.0],
                  [0.0, 0.0, 0.0, 1.0],
                  [-(k1 + k2) / m1, k2 / m1, -(c1 + c2) / m1, c2 / m1],
                  [k2 / m2, -k2 / m2, c2 / m2, -c2 / m2]])
    z0 = np.array([x1, x2, 0.0, 0.0])
    return np.array([(expm(a * t) @ z0)[:2] for t in np.asarray(times, dtype=float)])


def two_mass_cosimulation(fmu: str | Path, params: dict | None = None, max_internal_step: float = 1e-4):
    """The split two-mass oscillator as a ``CoSimulation`` (``a`` steps first)."""
    p = {**DEFAULTS, **(params or {})}
    a = Slave("a", fmu, dict(mass=p["m1"], stiffness=p["k1"], damping=p["c1"], initial_position=p["x1"],
                             max_internal_step=max_internal_step))
    b = Slave("b", fmu, dict(mass=p["m2"], stiffness=p["k2"], damping=p["c2"], initial_position=p["x2"],
                             max_internal_step=max_internal_step))
    connections = [Connection("b.spring_force", "a.force"),
                   Connection("a.position", "b.base_position"),
                   Connection("a.velocity", "b.base_velocity")]
    return CoSimulation([a, b], connections), p


def coupling_error(result: CoSimResult, params: dict) -> float:
    """Largest deviation of x1 and x2 from the closed form over the run (m)."""
    ref = two_mass_reference(result.time, **{k: params[k] for k in DEFAULTS})
    sim = np.column_stack([result["a.position"], result["b.position"]])
    return float(np.max(np.abs(sim - ref)))


@dataclass
class ConvergenceStudy:
    steps: np.ndarray
    errors: dict[str, np.ndarray]                 # per extrapolation
    defects: dict[str, np.ndarray] = field(default_factory=dict)   # max coupling defect of the force

    def orders(self) -> dict[str, np.ndarray]:
        """Observed orders log(e_i / e_{i+1}) / log(H_i / H_{i+1})."""
        ratio = np.log(self.steps[:-1] / self.steps[1:])
        return {k: np.log(e[:-1] / e[1:]) / ratio for k, e in self.errors.items()}

    def table(self) -> str:
        lines = ["H [s]      " + "  ".join(f"{k:>22s}" for k in self.errors)]
        orders = self.orders()
        for i, h in enumerate(self.steps):
            cells = []
            for k, e in self.errors.items():
                order = f"(order {orders[k][i - 1]:.2f})" if i else " " * 13
                cells.append(f"{e[i]:9.3e} {order}")
            lines.append(f"{h:<10.4g} " + "  ".join(f"{c:>22s}" for c in cells))
        return "\n".join(lines)

    def plot(self, path: str | Path) -> Path:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(5.5, 4.0))
        theory = {"constant": 1, "linear": 2}
        for k, e in self.errors.items():
            line, = ax.loglog(self.steps, e, "o-", label=f"Gauss-Seidel, {k} extrapolation")
            if k in theory:
                ax.loglog(self.steps, 0.5 * e[0] * (self.steps / self.steps[0]) ** theory[k], "--",
                          color=line.get_color(), lw=0.8, alpha=0.6, label=f"slope of order {theory[k]}")
        ax.set_xlabel("communication step H [s]")
        ax.set_ylabel("max |x - x_closed form| [m]")
        ax.set_title("two-mass oscillator split across two FMUs")
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = Path(path)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path


def convergence_study(fmu: str | Path, steps=(0.01, 0.005, 0.0025, 0.00125),
                      extrapolations=("constant", "linear"), stop_time: float = 1.0,
                      iterations: int = 0, params: dict | None = None, progress=None) -> ConvergenceStudy:
    """Error against the closed form for each communication step and extrapolation."""
    sim, p = two_mass_cosimulation(fmu, params)
    steps = np.asarray(steps, dtype=float)
    errors, defects = {}, {}
    for ex in extrapolations:
        e, d = [], []
        for h in steps:
            if progress:
                progress(f"two-mass oscillator: {ex} extrapolation, H = {h:g} s")
            result = sim.run(stop_time, step=float(h), extrapolation=ex, iterations=iterations)
            e.append(coupling_error(result, p))
            d.append(result.coupling_report()["b.spring_force -> a.force"]["max"])
        errors[ex], defects[ex] = np.array(e), np.array(d)
    return ConvergenceStudy(steps, errors, defects)
