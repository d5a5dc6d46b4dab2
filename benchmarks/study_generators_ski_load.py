"""The two ski_load generators on the same truth: the 64-element Exudyn ski of
exudyn_models/ski_load/synthetic.py against the finite-difference beam on snow of
exudyn_models/ski_load/independent.py.

    python benchmarks/study_generators_ski_load.py [--out FILE.json]

The preset ski A, flat (edge 0), the cycle 200, 450, 700, 950, 700, 450, 200 N, 14 stations, k = 1e7 N/m^3
(design cycle_flat).  Per hidden effect the rms and largest difference of the two penetrations [m], against
the two studies' noise (0.1 mm for the model-based cases, 0.02 mm for the independent ones).  Where both
implement the same law (no effect, nonlinear_snow, stiffness_scale, power_snow, and hypoplastic_snow with
the independent beam's unloading exponent fixed at m = 1: the library's straight branch) the difference is
the two discretizations'; hypoplastic_snow with the curved branch shows the law-shape difference.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

CASES = (("none", None, 0.0, None), ("nonlinear_snow", "nonlinear_snow", 5.0e3, None),
         ("hypoplastic_snow (m = 1)", "hypoplastic_snow", 4.0, 1.0),
         ("hypoplastic_snow (curved)", "hypoplastic_snow", 4.0, None),
         ("hypoplastic_snow r = 1.5 (curved)", "hypoplastic_snow", 1.5, None),
         ("stiffness_scale", "stiffness_scale", 0.7, None), ("power_snow", "power_snow", 0.3, None))


def main(argv=None) -> int:
    import numpy as np

    from exudyn_models.ski import COLUMNS
    from exudyn_models.ski_load import independent
    from exudyn_models.ski_load.synthetic import DESIGNS, design_stations, true_penetration

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the rows to this JSON file")
    args = ap.parse_args(argv)
    design = DESIGNS["cycle_flat"]
    rows = []
    for label, effect, value, exponent in CASES:
        ski, steps, pen = true_penetration(effect, value, design)
        table = {c: np.asarray(getattr(ski, c), dtype=float) for c in COLUMNS}
        x = design_stations(ski, design)
        fd = independent.solve_cycle(table, design.loads, k=design.k, effects={effect: value} if effect else {},
                                     stations=x, exponent=exponent)
        d = np.concatenate([pen[s.load][1] - e for s, e in zip(steps, fd)])
        per_step = [float(np.sqrt(np.mean((pen[s.load][1] - e) ** 2))) for s, e in zip(steps, fd)]
        rows.append({"case": label, "effect": effect, "value": value, "rms_m": float(np.sqrt(np.mean(d ** 2))),
                     "max_m": float(np.max(np.abs(d))), "rms_per_step_m": per_step,
                     "penetration_rms_m": float(np.sqrt(np.mean(np.concatenate([pen[s.load][1] for s in steps]) ** 2)))})
        r = rows[-1]
        print(f"{label:<34s} rms {r['rms_m'] * 1e6:7.2f} um  max {r['max_m'] * 1e6:7.2f} um  "
              f"(x 0.02 mm: {r['rms_m'] / 2e-5:5.2f}; of the penetration's rms {r['penetration_rms_m'] * 1e3:.3f} mm)  "
              f"per step [um] {' '.join(f'{v * 1e6:.1f}' for v in per_step)}", flush=True)
    if args.out:
        Path(args.out).write_text(json.dumps({"design": design.name, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
