"""The thesis model's boundary value problem from 80 or 200 starting nodes (Tab. 5.2-5.4).

``CarvedTurnSolver(model="seed")`` hands Eq. 5.8/5.9 to scipy's solve_bvp with
tol = 1e-3, starting from 80 collocation nodes; solve_bvp adds nodes until the
tolerance holds, so the start only changes the path.  This study solves every
cell of Tab. 5.2-5.4 from both starts and prints the CPU time and the largest
relative change of r, phi, Mx, contact ratio and peak pressure (measured:
36 s -> 21.5 s CPU, at most 1.2e-4, far inside the 10 % targets of the test).

Run:  python benchmarks/study_bvp_start_nodes.py   (about a minute of CPU)
"""
from __future__ import annotations

import time

from exudyn_models.solvers import scipy_bvp
from exudyn_models.turn.seed_tables import reproduce_tables

QUANTITIES = ("r", "phi_deg", "Mx", "contact_ratio", "max_pressure")


def tables(nodes: int):
    original = scipy_bvp.SeedBVP.__init__

    def start(self, *args, **kwargs):
        kwargs["nodes"] = nodes
        original(self, *args, **kwargs)
    scipy_bvp.SeedBVP.__init__ = start
    try:
        t0 = time.process_time()
        result = reproduce_tables("seed", sensitivity=False)
        return result, time.process_time() - t0
    finally:
        scipy_bvp.SeedBVP.__init__ = original


def main() -> None:
    (coarse, t80), (fine, t200) = tables(80), tables(200)
    print(f"CPU: 80 nodes {t80:.1f} s, 200 nodes {t200:.1f} s")
    for q in QUANTITIES:
        worst = max(abs(a[q] / b[q] - 1.0) for a, b in zip(coarse.turns, fine.turns))
        print(f"  {q:<14} largest relative change {worst:.2e}")
    worst = max(abs(a["contact_ratio"] - b["contact_ratio"]) for a, b in zip(coarse.schuss, fine.schuss))
    print(f"  schuss contact ratio: largest change {worst:.2e}")


if __name__ == "__main__":
    main()
