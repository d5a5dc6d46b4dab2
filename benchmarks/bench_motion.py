"""Speed of the motion analyses, as ratios against baselines measured in the same run.

python benchmarks/bench_motion.py
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import best_of  # noqa: E402

from analysis.motion.anthropometry import EXAMPLE_MEASURES, Anthropometry  # noqa: E402
from analysis.motion.inverse_dynamics import (InverseDynamics, Landmarks, constraint_jacobian,  # noqa: E402
                                              joint_loads, mass_vector, segment_poses)
from analysis.motion.skid import SkidAnalysis  # noqa: E402
from analysis.motion.smoothing import smooth_trajectories  # noqa: E402
from analysis.motion.synthetic_motion import landing  # noqa: E402
from analysis.motion.synthetic_tracks import giant_slalom_tracks  # noqa: E402


def per_frame_loop(model, y, ydd):
    """Baseline: one dense solve per frame in a Python loop."""
    fa = np.zeros(y.shape[1])
    fa[1::3] = -mass_vector(model)[0::3] * 9.806
    for k in range(y.shape[0]):
        G = constraint_jacobian(model, y[k])[0]
        np.linalg.solve(G.T, fa - mass_vector(model) * ydd[k])


def main():
    model = Anthropometry(EXAMPLE_MEASURES).skier()
    sim = landing(model)
    loop = best_of(lambda: per_frame_loop(model, sim.y, sim.ydd))
    batched = best_of(lambda: joint_loads(model, sim.t, sim.y, sim.ydd))
    print(f"inverse dynamics, {sim.t.size} frames x {sim.y.shape[1]} coordinates: per-frame loop "
          f"{loop * 1e3:.1f} ms (baseline)")
    print(f"  batched solve of G^T lambda = f_a - M y''   x{batched / loop:6.2f}")
    rng = np.random.default_rng(0)
    pts = sim.landmarks()
    lm = Landmarks(sim.t, np.arange(sim.t.size), {n: p + rng.normal(0, 0.005, p.shape) for n, p in pts.items()})
    poses = segment_poses(model, lm)
    smooth = best_of(lambda: smooth_trajectories(sim.t, poses, degree=3))
    full = best_of(lambda: InverseDynamics(model).run(lm))
    print(f"  landmarks -> knee loads (GCV smoothing incl.) x{full / loop:6.2f}   "
          f"(smoothing alone x{smooth / loop:.2f})")
    tracks = giant_slalom_tracks(rng, sigma=0.01)
    skid = best_of(lambda: SkidAnalysis(slope=tracks.slope).run(tracks.points))
    q = tracks.slope.to_plane(tracks.points.points).reshape(tracks.points.t.size, -1)
    smooth_skid = best_of(lambda: smooth_trajectories(tracks.points.t, q, degree=3))
    print(f"skid analysis, {tracks.points.t.size} frames: smoothing of 16 coordinates {smooth_skid * 1e3:.0f} ms "
          f"(baseline)")
    print(f"  whole analysis                               x{skid / smooth_skid:6.2f}")


if __name__ == "__main__":
    main()
