"""Write the synthetic motion example files of this folder (known truth, fixed seeds).

python tests/data/motion/generate.py [--overwrite]
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from analysis.cases import write_table  # noqa: E402
from analysis.motion.anthropometry import EXAMPLE_MEASURES  # noqa: E402
from analysis.motion.synthetic_motion import landing  # noqa: E402
from analysis.motion.synthetic_tracks import giant_slalom_tracks  # noqa: E402

HERE = Path(__file__).resolve().parent
LANDMARKS = ("ski_tip", "ski_tail", "ankle", "knee", "hip", "waist", "neck", "vertex", "shoulder", "elbow", "wrist")



def main(overwrite: bool = False) -> None:
    rng = np.random.default_rng(2024)
    tracks = giant_slalom_tracks(rng, sigma=0.01, skid_inner_deg=7.0, skid_outer_deg=2.0)
    write_table(HERE / "ski_points.csv", tracks.points.columns(), overwrite=overwrite, digits=7,
                comments=["synthetic giant-slalom tracks (the numbers of the thesis, abstract 6.4): 16 deg slope, 19.4 m/s, 50 frames/s,",
                          "apex radius 20 m, skid peaks 7 deg inner / 2 deg outer ski, 1 cm noise per coordinate"])
    rows = [(s, m, v) for s, d in EXAMPLE_MEASURES.items() for m, v in d.items()]
    write_table(HERE / "anthropometry.csv", {"segment": [r[0] for r in rows], "measure": [r[1] for r in rows],
                                             "value": [r[2] for r in rows]}, overwrite=overwrite, digits=7,
                comments=["illustrative measurements of a 75 kg racer (one side) and equipment, SI units"])
    sim = landing()
    pts = sim.landmarks()
    n = sim.t.size
    frame = np.repeat(np.arange(n), len(LANDMARKS))
    xz = np.stack([pts[name] for name in LANDMARKS], axis=1) + rng.normal(0.0, 0.005, (n, len(LANDMARKS), 2))
    write_table(HERE / "landmarks.csv", {"frame": frame, "t": sim.t[frame],
                                         "landmark": np.tile(np.array(LANDMARKS, dtype=object), n),
                                         "x": xz[..., 0].ravel(), "z": xz[..., 1].ravel()}, overwrite=overwrite, digits=7,
                comments=["synthetic jump landing on a 27 deg slope at 180 Hz (forward simulation with known",
                          "joint torques), 5 mm noise per landmark coordinate; x forward, z up"])
    print(f"wrote the examples in {HERE} (ski_points, anthropometry, landmarks)")


if __name__ == "__main__":
    main(overwrite="--overwrite" in sys.argv)
