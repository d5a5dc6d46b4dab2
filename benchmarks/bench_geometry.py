"""Speed of the geometry pieces, as ratios against baselines measured in the same run.

    python benchmarks/bench_geometry.py

* circle fit: the thesis's algebraic fit (baseline) vs the geometric fit vs a brute-force
  Nelder-Mead minimization of the same objective (Eq. 4.14);
* track smoothing: a given lam (baseline) vs GCV, 40 and 400 points;
* cross-section: EI/GJ of one section (baseline) vs a whole ski from layers (all stations);
* skiing equation: closed form (baseline) vs the numerical angulation form (Eq. 4.11).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

from analysis.track import algebraic_residuals, fit_circle_algebraic, fit_circle_geometric, smooth_track  # noqa: E402
from analysis.howe import solve_skiing_equation, solve_skiing_equation_angulation  # noqa: E402
from exudyn_models.ski.cross_section import section, ski_from_layers  # noqa: E402
from exudyn_models.ski.presets import example_layers  # noqa: E402


def timed(fn, repeat=5):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def report(title, rows):
    base = rows[0][1]
    print(f"\n{title}")
    for name, t in rows:
        print(f"  {name:<44} {t * 1e3:9.3f} ms   x{t / base:8.1f}")


def main():
    rng = np.random.default_rng(0)
    t = np.radians(np.linspace(0, 90, 40))
    x, y = 15 * np.cos(t) + rng.normal(0, 0.05, 40), 15 * np.sin(t) + rng.normal(0, 0.05, 40)
    f = lambda p: float(np.sum(algebraic_residuals(x, y, *p) ** 2))
    report("circle fit, 40 points", [
        ("algebraic, Eq. 4.14 exact (baseline)", timed(lambda: fit_circle_algebraic(x, y))),
        ("geometric (least_squares)", timed(lambda: fit_circle_geometric(x, y))),
        ("brute force Nelder-Mead on Eq. 4.14", timed(lambda: minimize(f, [0, 0, 5], method="Nelder-Mead"), 2)),
    ])

    t4 = np.radians(np.linspace(0, 90, 400))
    x4, y4 = 15 * np.cos(t4) + rng.normal(0, 0.05, 400), 15 * np.sin(t4) + rng.normal(0, 0.05, 400)
    report("track smoothing", [
        ("40 points, given lam (baseline)", timed(lambda: smooth_track(x, y, lam=1.0))),
        ("40 points, GCV", timed(lambda: smooth_track(x, y))),
        ("400 points, GCV", timed(lambda: smooth_track(x4, y4), 2)),
    ])

    layers = example_layers()
    planform = dict(contact_length=1.60, length=1.79, tail_width=0.100, waist_width=0.064, shovel_width=0.110)
    report("cross-section", [
        ("one section, EI and GJ (baseline)", timed(lambda: (lambda s: (s.EI, s.GJ))(section(layers, 0.033)))),
        ("whole ski from layers (184 stations)", timed(lambda: ski_from_layers(layers, planform), 2)),
    ])

    args = (9.0, 15.8, np.radians(20), np.radians(90))
    report("skiing equation", [
        ("Eq. 5.12 closed form (baseline)", timed(lambda: solve_skiing_equation(*args), 20)),
        ("Eq. 4.11 numerical, gamma = 5 deg", timed(lambda: solve_skiing_equation_angulation(*args, 0.087), 5)),
    ])


if __name__ == "__main__":
    main()
