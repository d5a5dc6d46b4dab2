"""Write the synthetic material-test example files of this folder (known truth, fixed seeds).

python tests/data/material/generate.py [--overwrite]
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from analysis.cases import write_table  # noqa: E402
from analysis.material.synthetic import (REFERENCE_SETUP, reference_GJ, synthetic_bending_test,  # noqa: E402
                                         synthetic_penetration_tests, synthetic_shear_tests)
from analysis.material.torsion import TorsionSetup, twist_from_stiffness  # noqa: E402

HERE = Path(__file__).resolve().parent



def main(overwrite: bool = False) -> None:
    rng = np.random.default_rng(2024)
    syn = synthetic_bending_test(rng)
    write_table(HERE / "bending.csv", {"x": np.tile(syn.x, 2), "F": np.repeat(syn.loads, syn.x.size),
                                       "h": syn.h.ravel()}, overwrite=overwrite, digits=7,
                comments=["synthetic three-point bending test: EI(x) = 30 + 130 exp(-(x/0.5)^2) N m^2,",
                          "supports -0.75 and 0.85 m, load at 0, loads 50 and 250 N (+ 8 N dead load),",
                          "downward deflection h [m] with 0.01 mm gauge noise per reading"])
    x = np.linspace(-0.85, 0.95, 37)
    write_table(HERE / "geometry.csv", {"x": x, "half_width": 0.034 + 0.012 * (x / 0.9) ** 2,
                                        "thickness": 0.018 - 0.008 * (x / 0.9) ** 2,
                                        "camber": 0.004 * np.cos(np.pi * x / 1.8) ** 2,
                                        "line_density": np.full_like(x, 0.95)}, overwrite=overwrite, digits=7,
                comments=["illustrative ski geometry (x from tail to shovel, origin at the mounting point)"])
    sigma = np.radians(0.02)
    for name, setup in (("torsion_tail.csv", TorsionSetup(0.0, -0.75)), ("torsion_shovel.csv", TorsionSetup(0.0, 0.85))):
        lo, hi = setup.interval
        xs = np.arange(lo + 0.02, hi - 1e-9, 0.02)
        phi = np.array([twist_from_stiffness(xs, reference_GJ, T, setup) for T in (5.0, 25.0)])
        phi = phi + rng.normal(0.0, sigma, phi.shape)
        write_table(HERE / name, {"x": np.tile(xs, 2), "T": np.repeat([5.0, 25.0], xs.size),
                                  "phi_deg": np.degrees(phi).ravel()}, overwrite=overwrite, digits=7,
                    comments=[f"synthetic torsion test: GJ(x) = 40 + 60 exp(-(x/0.5)^2) N m^2/rad, clamp at "
                              f"{setup.clamp:g} m, torque at {setup.torque_point:g} m, 0.02 deg noise"])
    pen = synthetic_penetration_tests(rng)
    write_table(HERE / "penetration.csv", {"series": pen.series, "F": pen.F, "e": pen.e,
                                           "edge_deg": np.degrees(pen.edge), "H": pen.H, "L": pen.L},
                overwrite=overwrite, digits=7,
                comments=["synthetic penetration tests from the seed's law c1..c4 = 0.45, 0.06, 0.20, 0.45",
                          "(p N/mm^2, e mm, H N/mm^3, beta rad), L = 0.2 m, 30 % lognormal scatter; SI here (H in N/m^3)"])
    sh = synthetic_shear_tests(rng)
    write_table(HERE / "shear.csv", {"M": sh.M, "r": sh.r, "B": sh.B, "e": sh.e, "edge_deg": np.degrees(sh.edge),
                                     "snow": sh.snow}, overwrite=overwrite, digits=7,
                comments=["synthetic shear tests: 79 tests, four snows, no dependency on e or the edge angle"])
    print(f"wrote the examples in {HERE} (bending, geometry, torsion_tail/shovel, penetration, shear)")


if __name__ == "__main__":
    main(overwrite="--overwrite" in sys.argv)
