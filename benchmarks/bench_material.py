"""Speed of the material-test fits, as ratios against baselines measured in the same run.

python benchmarks/bench_material.py
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import best_of  # noqa: E402

from analysis.material.bending import BendingTest, naive_flexural_stiffness  # noqa: E402
from analysis.material.regression import fit_linear  # noqa: E402
from analysis.material.snow_penetration import SEED_TERMS, PenetrationLaw, _columns, select_terms  # noqa: E402
from analysis.material.synthetic import synthetic_bending_test, synthetic_penetration_tests  # noqa: E402


def main():
    syn = synthetic_bending_test(np.random.default_rng(0))
    h = syn.h[1] - syn.h[0]
    naive = best_of(lambda: naive_flexural_stiffness(syn.x, h, 200.0, syn.setup))
    spline = best_of(lambda: BendingTest(syn.setup, sigma=1.4e-5).fit(syn.x, h, 200.0))
    fixed = best_of(lambda: BendingTest(syn.setup, lam=1e-6).fit(syn.x, h, 200.0))
    print(f"bending, {syn.x.size} positions: naive differences {naive * 1e3:.3f} ms (baseline)")
    print(f"  spline with smoothing search  x{spline / naive:8.0f}   ({spline * 1e3:.1f} ms)")
    print(f"  spline with fixed smoothing   x{fixed / naive:8.0f}   ({fixed * 1e3:.1f} ms)")

    data = synthetic_penetration_tests(np.random.default_rng(1))
    X = _columns(SEED_TERMS, data.e, data.edge, data.H, data.L)
    ols = best_of(lambda: fit_linear(X, data.F, list(SEED_TERMS)))
    law = best_of(lambda: PenetrationLaw().fit(data))
    truth0 = {"a_beta": 0.45e6, "a_H": 0.06e-3, "a_beta2H": 0.2e-3, "b_H": 0.0}
    active = synthetic_penetration_tests(np.random.default_rng(0), coefficients=truth0)
    qp = best_of(lambda: PenetrationLaw(weighting="absolute").fit(active))
    sel = best_of(lambda: select_terms(data), repeat=2)
    print(f"penetration, {len(data)} tests: one unconstrained least squares {ols * 1e3:.2f} ms (baseline)")
    print(f"  seed law, relative weights (4 solves)        x{law / ols:6.1f}")
    print(f"  seed law with an active constraint (SLSQP)   x{qp / ols:6.1f}")
    print(f"  term selection from 8 candidate terms        x{sel / ols:6.1f}")


if __name__ == "__main__":
    main()
