"""Figures of a point-mass fit: measured vs fitted, and the residuals (PNG, matplotlib Agg).

No pyplot state is touched: the figure is built on its own Agg canvas.
"""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def plot_fit(fit, path, *, title: str | None = None) -> Path:
    """Write the figure of ``fit`` (a :class:`PointMassFit`) to ``path``; returns the path."""
    exp = fit.experiment
    fig = Figure(figsize=(8.0, 7.5))
    FigureCanvasAgg(fig)
    ax_data, ax_res, ax_speed = fig.subplots(3, 1, gridspec_kw={"height_ratios": [3, 2, 2]})
    traj = fit.trajectory
    res = fit.residuals
    sigma = fit.sigma
    if exp.kind == "straight_run":
        x = exp.photocell_x
        grid = np.linspace(exp.geometry.q_start, x[-1], 200)[1:]
        t_model, _ = traj.crossing_times(grid)
        ax_data.plot(grid, t_model, "-", color="C0", label="model")
        ax_data.plot(x, exp.times, "o", color="C3", label="photocells (measured)")
        ax_data.set_ylabel("time t [s]")
        ax_res.axhspan(-1e3 * sigma, 1e3 * sigma, color="0.9", label="±1 sigma")
        ax_res.plot(x, 1e3 * res, "o-", color="C3")
        ax_res.set_ylabel("measured - model [ms]")
        y = traj.state(t_model)
        ax_speed.plot(grid, y[1], color="C0", label="speed [m/s]")
        ax_speed.set_xlabel("horizontal position x [m]")
    else:
        t = exp.times
        grid = np.linspace(0.0, t[-1], 300)
        y = traj.state(grid)
        if exp.kind == "traverse":
            ax_data.plot(grid, y[0], "-", color="C0", label="model")
            ax_data.plot(t, exp.positions, ".", color="C3", ms=3, label="measured")
            ax_data.set_ylabel("arc length s [m]")
            r_t, r = t, res
        else:
            pos = exp.geometry.position(y[0])
            ax_data.plot(pos[:, 0], pos[:, 1], "-", color="C0", label="model")
            ax_data.plot(exp.positions[:, 0], exp.positions[:, 1], ".", color="C3", ms=3, label="measured")
            ax_data.set_xlabel("x [m]")
            ax_data.set_ylabel("y [m]")
            r_t, r = t, None
        ax_res.axhspan(-1e2 * sigma, 1e2 * sigma, color="0.9", label="±1 sigma")
        if r is None:
            for k, (axis, color) in enumerate(zip("xyz", ("C3", "C1", "C4"))):
                ax_res.plot(r_t, 1e2 * res.reshape(-1, 3)[:, k], ".", color=color, ms=3, label=axis)
        else:
            ax_res.plot(r_t, 1e2 * r, ".", color="C3", ms=3)
        if r is not None and r.size >= 30:
            k = max(5, r.size // 30)
            ax_res.plot(r_t[k // 2: r.size - (k - 1) // 2], 1e2 * np.convolve(r, np.ones(k) / k, "valid"),
                        "-", color="k", lw=1.2, label=f"running mean of {k}")
        ax_res.set_ylabel("measured - model [cm]")
        ax_speed.plot(grid, y[1], color="C0", label="speed [m/s]")
        ax_speed.set_xlabel("time t [s]")
    ax_res.axhline(0.0, color="0.5", lw=0.8)
    ax_speed.set_ylabel("speed [m/s]")
    if exp.kind != "traverse":
        p = fit.vector
        normal = np.array([fit.model.forces(0.0, 0.0, float(q), float(v), p)[0] for q, v in zip(y[0], y[1])])
        ax_n = ax_speed.twinx()
        ax_n.plot(grid, normal / (exp.mass * exp.g), "--", color="C2")
        ax_n.set_ylabel("normal force N / (m g), dashed", color="C2")
    ax_data.legend(loc="best", fontsize=8)
    ax_res.legend(loc="best", fontsize=8)
    params = ", ".join(f"{k} = {e.value:.4g}" for k, e in fit.parameters.items())
    text = title or f"{exp.title}. {fit.model.describe()}: {params}; rms {fit.rms:.3g} {exp.unit}"
    fig.suptitle("\n".join(textwrap.wrap(text, 110)), fontsize=8)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path
