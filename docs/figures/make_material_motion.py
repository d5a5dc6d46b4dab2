"""Regenerate the figures and verification numbers of docs/material.md and docs/motion.md.

python docs/figures/make_material_motion.py   (about 15 s; overwrites the PNGs in docs/figures)
"""
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analysis.material.bending import BendingTest, naive_flexural_stiffness  # noqa: E402
from analysis.material.load_steps import load_difference  # noqa: E402
from analysis.material.plots import plot_penetration, plot_shear, plot_stiffness  # noqa: E402
from analysis.material.snow_penetration import PROPORTIONAL_TERMS, PenetrationLaw, select_terms  # noqa: E402
from analysis.material.snow_shear import dependency_test  # noqa: E402
from analysis.material.synthetic import (reference_EI, seed_law_si, synthetic_bending_test,  # noqa: E402
                                         synthetic_penetration_tests, synthetic_shear_tests)
from analysis.motion.anthropometry import EXAMPLE_MEASURES, Anthropometry  # noqa: E402
from analysis.motion.inverse_dynamics import SEED_TABLE_3_2, InverseDynamics, Landmarks, joint_loads  # noqa: E402
from analysis.motion.plots import plot_knee, plot_skid  # noqa: E402
from analysis.motion.skid import SkidAnalysis  # noqa: E402
from analysis.motion.synthetic_motion import landing  # noqa: E402
from analysis.motion.synthetic_tracks import exact_area, giant_slalom_tracks  # noqa: E402

OUT = Path(__file__).resolve().parent
LANDMARKS = ("ski_tip", "ski_tail", "ankle", "knee", "hip", "waist", "neck", "vertex", "shoulder", "elbow", "wrist")


def bending():
    rows = []
    for seed in range(5):
        syn = synthetic_bending_test(np.random.default_rng(seed))
        d = load_difference(np.tile(syn.x, 2), np.repeat(syn.loads, syn.x.size), syn.h.ravel())
        prof = BendingTest(syn.setup, sigma=1e-5 * d.noise_factor).fit(d.x, d.delta, d.load_change)
        xt = np.linspace(*prof.trusted, 400)
        xn, en = naive_flexural_stiffness(d.x, d.delta, d.load_change, syn.setup)
        m = (xn >= prof.trusted[0]) & (xn <= prof.trusted[1])
        rows.append((np.max(np.abs(prof.value(xt) / reference_EI(xt) - 1)),
                     np.sqrt(np.mean((prof.value(xt) / reference_EI(xt) - 1) ** 2)),
                     np.max(np.abs(en[m] / reference_EI(xn[m]) - 1)),
                     np.sqrt(np.mean((en[m] / reference_EI(xn[m]) - 1) ** 2))))
        if seed == 0:
            plot_stiffness(OUT / "material_bending.png", [prof], naive={"EI": [(xn, en)]},
                           truth={"EI": reference_EI},
                           title="known EI(x), 0.01 mm gauge noise, readings every 2 cm")
    print("bending (max, rms relative error over the middle 80 %; spline then naive):")
    for r in rows:
        print("  spline max %.2f %% rms %.2f %%   naive max %.0f %% rms %.0f %%" % tuple(100 * v for v in r))


def snow():
    truth = seed_law_si()
    d = synthetic_penetration_tests(np.random.default_rng(2))
    law = PenetrationLaw().fit(d)
    print(law.summary())
    for t, v in truth.items():
        lo, hi = law.interval95_seed_units(t)
        print(f"  {t}: true {v / {'a_beta': 1e6, 'a_H': 1e-3, 'a_beta2H': 1e-3, 'b_H': 1}[t]:.3g} in [{lo:.4g}, {hi:.4g}]")
    sel = select_terms(d)
    print("selection:", [(s.dropped, round(s.p_value, 3)) for s in sel.steps[1:]], "->", sel.law.terms)
    prop = PenetrationLaw(PROPORTIONAL_TERMS).fit(d)
    plot_penetration(OUT / "material_penetration.png", d, law, prop)
    for w in ("relative", "absolute"):
        c = PenetrationLaw(PROPORTIONAL_TERMS, weighting=w).fit(d)
        print(f"proportional c on higher-order data ({w} weights): {c.linear.coef[0]:.3g} {c.linear['b_H'].ci95}")
    dp = synthetic_penetration_tests(np.random.default_rng(1), coefficients={"b_H": 1.21})
    c = PenetrationLaw(PROPORTIONAL_TERMS).fit(dp)
    print(f"proportional c on c = 1.21 data: {c.linear.coef[0]:.4g} {c.linear['b_H'].ci95}")
    bias = PenetrationLaw().fit(synthetic_penetration_tests(np.random.default_rng(4), scatter="depth"))
    print("scatter in the depth (inverse regression):", {t: round(v, 4) for t, v in bias.seed_units().items()})
    sh = synthetic_shear_tests(np.random.default_rng(0))
    print(dependency_test(sh).verdict)
    plot_shear(OUT / "material_shear.png", sh)


def skid():
    kw = dict(skid_inner_deg=7.0, skid_outer_deg=2.0)
    tr = giant_slalom_tracks(np.random.default_rng(2), sigma=0.01, **kw)
    res = SkidAnalysis(slope=tr.slope).run(tr.points)
    plot_skid(OUT / "motion_skid.png", res, truth_alpha=tr.alpha[5:-5])
    A = exact_area(kw, res.t)
    print("skid: alpha rms error %.3f deg" % math.degrees(np.sqrt(np.mean((res.alpha - tr.alpha[5:-5]) ** 2))))
    for t in res.turns:
        m = (res.t >= t.start) & (res.t <= t.end)
        print(f"  turn {t.index} inner {t.inner}: " + ", ".join(
            f"{s} peak {v['peak_alpha_deg']:.2f} deg A {v['mean_area_cm2_per_cm']:.2f} (true {100 * A[m, k].mean():.2f})"
            for k, (s, v) in enumerate(t.skis.items())) + f", min radius {t.min_radius:.1f} m")


def knee():
    model = Anthropometry(EXAMPLE_MEASURES).skier()
    sim = landing(model)
    pts = sim.landmarks()
    keep = slice(20, sim.t.size - 20)
    true = joint_loads(model, sim.t[keep], sim.y[keep], sim.ydd[keep]).knee()
    print("knee extremes (forward simulation):", {k: round(v) for k, v in
                                                  joint_loads(model, sim.t, sim.y, sim.ydd).knee().extremes().items()})
    for sigma in (0.001, 0.005, 0.02):
        errs = []
        for seed in range(4):
            rng = np.random.default_rng(seed)
            lm = Landmarks(sim.t, np.arange(sim.t.size),
                           {n: pts[n] + rng.normal(0, sigma, pts[n].shape) for n in LANDMARKS})
            est = InverseDynamics(model).run(lm).knee()
            errs.append([np.sqrt(np.mean((getattr(est, a) - getattr(true, a)) ** 2)) / np.abs(getattr(true, a)).max()
                         for a in ("shear", "compression", "moment")])
            if sigma == 0.005 and seed == 0:
                plot_knee(OUT / "motion_knee.png", est, truth=true, reference=SEED_TABLE_3_2["present study"])
        print(f"  sigma {sigma * 1e3:g} mm: worst of 4 RMS/peak shear {max(e[0] for e in errs):.3f}, "
              f"compression {max(e[1] for e in errs):.3f}, moment {max(e[2] for e in errs):.3f}")


if __name__ == "__main__":
    bending()
    snow()
    skid()
    knee()
