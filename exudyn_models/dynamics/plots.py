"""Pictures of a sledge run: the track, the turn radius along it, sideslip and speed, penetration."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def plot_sledge(result, sledge, path: str | Path, outer: str = "right") -> Path:
    """Four panels (PNG, matplotlib Agg): track on the slope, radius along the track (Eq. 4.15/4.16)
    with the outer ski's carving radius and Howe's r_H, sideslip and speed, edge penetration."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    a = ax[0, 0]
    for name, style in (("com", "-"), (outer, "--")):
        xy = result.track(name)
        a.plot(xy[:, 0], xy[:, 1], style, label="centre of mass" if name == "com" else f"{name} (outer) binding")
    a.set_aspect("equal", adjustable="datalim")
    a.invert_yaxis()
    a.set_xlabel("X, slope horizontal [m]")
    a.set_ylabel("Y, down the fall line [m]")
    a.legend(fontsize=8)
    a.set_title("track")
    a = ax[0, 1]
    try:
        radius = result.turn_radius(outer, t_min=min(0.15, 0.1 * result.time[-1]))
        m = radius.interior
        a.plot(radius.time[m], radius.radius[m], label="track, smoothing splines (Eq. 4.15/4.16)")
    except ValueError:
        pass
    a.plot(result.obs_time, result[f"{outer}.edge_radius"], ":", label="carving radius of the outer ski's edge")
    a.axhline(sledge.howe_radius(), color="k", lw=0.8, label="Howe r_H = R cos(phi) (Eq. 4.10)")
    a.set_ylim(0, 3 * sledge.howe_radius())
    a.set_xlabel("t [s]")
    a.set_ylabel("radius [m]")
    a.legend(fontsize=8)
    a.set_title("turn radius")
    a = ax[1, 0]
    a.plot(result.obs_time, np.degrees(result["frame.sideslip"]), label="sideslip [deg]")
    a.plot(result.obs_time, result["frame.speed"], label="speed [m/s]")
    a.plot(result.obs_time, result[f"{outer}.lateral_slip"] * 10, label="outer edge slip x 10 [m/s]")
    a.set_xlabel("t [s]")
    a.legend(fontsize=8)
    a.set_title("sideslip and speed")
    a = ax[1, 1]
    for name in ("left", "right"):
        a.plot(result.obs_time, 1e3 * result[f"{name}.max_penetration"], label=f"{name}: deepest edge")
        a.plot(result.obs_time, 1e3 * result[f"{name}.tail_penetration"], "--", label=f"{name}: rear quarter")
    a.set_xlabel("t [s]")
    a.set_ylabel("penetration [mm]")
    a.legend(fontsize=8)
    a.set_title("penetration of the loaded edges")
    info = sledge.assumptions()
    fig.suptitle(f"sledge on {sledge.skis[0].ski.name}, {sledge.snow.describe()}, edge "
                 f"{info['edge_angle_deg']:.0f} deg, slope {info['slope_deg']:.0f} deg, {info['mass_kg']:.0f} kg")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sledge_table(result) -> tuple[list[str], np.ndarray]:
    """(header, rows) of the observations at ``obs_time`` (for a CSV)."""
    names = sorted(result.observations)
    return ["time"] + names, np.column_stack([result.obs_time] + [result[n] for n in names])


def key_figures(result, sledge) -> dict:
    """The run in numbers: start and end radii (least-squares circles, Eq. 4.14), Howe's r_H, sideslip."""
    t = result.time
    third = t[-1] / 3.0
    out = {"assumptions": sledge.assumptions(), "snow": sledge.snow.describe(),
           "howe_radius_m": sledge.howe_radius(), "duration_s": float(t[-1]),
           "real_time_factor": float(t[-1] / result.wall_time) if result.wall_time else None,
           "final": {k: float(v[-1]) for k, v in result.observations.items() if k.startswith("frame.")}}
    for label, (a, b) in (("first_third", (min(0.15, third / 2), third)), ("last_third", (2 * third, t[-1]))):
        try:
            r = result.circle_radius("right", a, b)
            out[f"outer_track_radius_{label}_m"] = r
            out[f"outer_track_radius_{label}_over_rH"] = r / sledge.howe_radius()
        except ValueError:
            out[f"outer_track_radius_{label}_m"] = None
    out["final_sideslip_deg"] = math.degrees(float(result["frame.sideslip"][-1]))
    return out
