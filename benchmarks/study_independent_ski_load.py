"""The ski_load diagnosis on loading-unloading cycles we did not generate with our model.

    python benchmarks/study_independent_ski_load.py [--seeds 3] [--elements 24] [--sigma 5e-5 2e-5]

The data come from the finite-difference beam on snow of exudyn_models/ski_load/independent.py
(written from the thesis's equations without the project's model code), whose unloading branch is
curved (p ~ (e - e_p)^m, m = 1.375 at the unloading ratio 4) where the library's hypoplastic_snow unloads on a straight line.  The cycle
200, 450, 700, 950, 700, 450, 200 N, 14 stations per step, a flat ski.  Expected: hypoplastic_snow,
and no second effect (the data have no threshold and the ski is as stiff as its table).  Prints per
case the effects added, the rms ladder against the noise and the stopping decision (minutes per case).
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

LOADS = (200.0, 450.0, 700.0, 950.0, 700.0, 450.0, 200.0)


def run(sigma: float, seed: int, elements: int) -> dict:
    from analysis.cases import load_case
    from analysis.diagnosis import diagnose
    from exudyn_models.ski_load.experiment import SkiLoadExperiment
    from exudyn_models.ski_load.independent import Design, write_case

    with tempfile.TemporaryDirectory() as tmp:
        folder, _, _, _ = write_case(Path(tmp) / "cycle", effects={"hypoplastic_snow": 4.0},
                                     design=Design(loads=LOADS, stations=14), sigma=sigma, seed=seed)
        exp = SkiLoadExperiment.from_case(load_case(folder), elements=elements)
        t0 = time.perf_counter()
        d = diagnose(exp)
    return {"sigma": sigma, "seed": seed, "verdict": d.verdict, "effects": list(d.final.effects),
            "ladder": [round(r / d.noise_rms, 2) for r in d.ladder.rms], "unexplained": d.unexplained,
            "decision": d.steps[-1].reason if d.steps else "", "seconds": round(time.perf_counter() - t0, 1)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--elements", type=int, default=24)
    ap.add_argument("--sigma", type=float, nargs="+", default=[5e-5, 2e-5], help="noise [m]")
    args = ap.parse_args(argv)
    right = total = 0
    for sigma in args.sigma:
        for seed in range(1, args.seeds + 1):
            r = run(sigma, seed, args.elements)
            total += 1
            right += r["effects"] == ["hypoplastic_snow"] and not r["unexplained"]
            print(f"sigma {sigma * 1e3:.3g} mm seed {seed}: {r['verdict']}; effects {r['effects']}; rms/noise "
                  f"{r['ladder']}; {r['seconds']} s\n    last decision: {r['decision']}", flush=True)
    print(f"hypoplastic_snow alone: {right} / {total}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
