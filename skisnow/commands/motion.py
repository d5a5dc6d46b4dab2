"""``skisnow motion skid`` and ``skisnow motion knee``: skidding from tracks (6.4), knee loads (3.2.4)."""
from __future__ import annotations

import sys
from pathlib import Path

from skisnow.commands import add_group, add_output_arguments
from skisnow.output import check_file, planned_folder, refuse_existing, write_json


def register(subparsers) -> None:
    sub = add_group(subparsers, "motion", "skidding from ski tracks; knee loads by inverse dynamics")

    k = sub.add_parser("skid", help="ski angle to the direction of travel and shear-off area per turn (Mössner, Sec. 6.4)",
                       description="CSV columns frame,t,ski,point,x,y[,z]: four points per ski (1 = tail .. 4 = tip), "
                                   "two skis; with z the points are 3-D and are projected onto the slope plane.")
    k.add_argument("points", help="ski-point CSV")
    k.add_argument("--slope-deg", type=float, help="slope inclination [deg] (default: plane fitted to the points)")
    k.add_argument("--fall-azimuth-deg", type=float, default=0.0,
                   help="horizontal direction of the fall line from +x towards +y [deg] (with --slope-deg)")
    k.add_argument("--sigma", type=float, help="point noise [m] (quintic smoothing with this target; default GCV cubic)")
    k.add_argument("--min-turn", type=float, default=0.4, help="shortest turn [s] (shorter sign changes are noise)")
    k.add_argument("--trim", type=int, default=5, help="frames dropped at each end after smoothing")
    add_output_arguments(k, "skid", "skid.json")
    k.set_defaults(func=run_skid)

    n = sub.add_parser("knee", help="resultant knee force and moment by planar inverse dynamics (Mössner, Sec. 3.2.4)",
                       description="Landmark CSV columns frame,t,landmark,x,z (sagittal plane, z up, skier facing +x). "
                                   "Landmarks: ski_tip, ski_tail, ankle, knee, hip, waist, neck, vertex, shoulder, elbow, wrist.")
    n.add_argument("landmarks", help="landmark CSV")
    src = n.add_mutually_exclusive_group(required=True)
    src.add_argument("--anthropometry", help="CSV segment,measure,value (Hanavan-type model)")
    src.add_argument("--inertia", help="CSV segment,mass,inertia,length,com_from_upper[,com_forward]")
    n.add_argument("--ski-front", type=float, default=0.95, help="with --inertia: binding to ski tip [m]")
    n.add_argument("--ski-rear", type=float, default=0.85, help="with --inertia: binding to ski tail [m]")
    n.add_argument("--facing", choices=("+x", "-x"), default="+x", help="direction the skier faces")
    n.add_argument("--degree", type=int, choices=(3, 5), default=3, help="smoothing spline degree (3: GCV)")
    n.add_argument("--sigma", type=float, help="landmark noise [m] (needed by --degree 5, else estimated)")
    n.add_argument("--trim", type=int, default=20, help="frames dropped at each end (the thesis: 20)")
    add_output_arguments(n, "knee", "knee.json")
    n.set_defaults(func=run_knee)


def run_skid(args) -> int:
    from analysis.cases import write_table
    from analysis.motion.plots import plot_skid
    from analysis.motion.skid import SkidAnalysis
    from analysis.motion.ski_points import SkiPoints
    from analysis.motion.slope import SlopePlane

    check_file(args.json, "--json", parents=args.parents)
    out = planned_folder(args.output, "skid", parents=args.parents)
    json_path = Path(args.json) if args.json else out / "skid.json"
    targets = [json_path, out / "skid_frames.csv", out / "skid_turns.csv", out / "skid.png"]
    refuse_existing(targets, args.overwrite)
    points = SkiPoints.read(args.points)   # read and analysed before any folder is made
    slope = SlopePlane.from_inclination(args.slope_deg, args.fall_azimuth_deg) if args.slope_deg is not None else None
    res = SkidAnalysis(slope=slope, sigma=args.sigma, degree=5 if args.sigma else 3,
                       min_turn_duration=args.min_turn, trim=args.trim).run(points)
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "skid_frames.csv", res.columns(), overwrite=args.overwrite,
                comments=["alpha_deg: ski axis to direction of travel, counter-clockwise positive; "
                          "area_cm2_per_cm: shear-off area per cm of track (Mössner, Sec. 6.4)"])
    rows = [dict(turn=t.index, start=t.start, end=t.end, duration=t.duration,
                 direction="left" if t.direction > 0 else "right", complete=int(t.complete), ski=ski,
                 role=v["role"], radius=t.radius, min_radius=t.min_radius, track_length=t.track_length,
                 mean_speed=t.mean_speed, **{k: v[k] for k in ("peak_alpha_deg", "mean_abs_alpha_deg",
                                                                "mean_alpha_into_turn_deg", "mean_area_cm2_per_cm",
                                                                "max_area_cm2_per_cm")})
            for t in res.turns for ski, v in t.skis.items()]
    if rows:
        write_table(out / "skid_turns.csv", {k: [r[k] for r in rows] for k in rows[0]}, overwrite=args.overwrite)
    plot_skid(out / "skid.png", res)
    write_json(json_path, res.to_dict(), overwrite=args.overwrite)
    for t in res.turns:
        i, o = t.skis[t.inner], t.skis[t.outer]
        print(f"turn {t.index} ({'left' if t.direction > 0 else 'right'}{'' if t.complete else ', partial'}): "
              f"{t.duration:.2f} s, {t.track_length:.1f} m, radius {t.radius:.1f} m; "
              f"inner {t.inner}: peak alpha {i['peak_alpha_deg']:.1f} deg, A {i['mean_area_cm2_per_cm']:.1f} cm^2/cm; "
              f"outer {t.outer}: {o['peak_alpha_deg']:.1f} deg, {o['mean_area_cm2_per_cm']:.1f} cm^2/cm")
    print(f"wrote {json_path} and tables, figure in {out}", file=sys.stderr)
    return 0


def run_knee(args) -> int:
    from analysis.cases import write_table
    from analysis.motion.anthropometry import Anthropometry
    from analysis.motion.inverse_dynamics import SEED_TABLE_3_2, InverseDynamics, Landmarks
    from analysis.motion.plots import plot_knee
    from analysis.motion.segments import planar_skier, read_inertial_parameters

    check_file(args.json, "--json", parents=args.parents)
    out = planned_folder(args.output, "knee", parents=args.parents)
    json_path = Path(args.json) if args.json else out / "knee.json"
    refuse_existing([json_path, out / "knee.csv", out / "knee.png"], args.overwrite)
    if args.anthropometry:   # read and analysed before any folder is made
        model = Anthropometry.read(args.anthropometry).skier()
    else:
        model = planar_skier(read_inertial_parameters(args.inertia), ski_front=args.ski_front, ski_rear=args.ski_rear)
    landmarks = Landmarks.read(args.landmarks)
    facing = 1.0 if args.facing == "+x" else -1.0
    loads = InverseDynamics(model, sigma=args.sigma, degree=args.degree, trim=args.trim, facing=facing).run(landmarks)
    knee = loads.knee()
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "knee.csv", knee.columns(), overwrite=args.overwrite,
                comments=["knee loads of the thigh on the shank in the shank frame (Mössner, Fig. 3.5): shear anterior +, "
                          "compression along the shank (negative = compressive), moment extensor -; "
                          "force_x, force_z in the world frame; SI units"])
    plot_knee(out / "knee.png", knee, reference=SEED_TABLE_3_2["present study"])
    ext = knee.extremes()
    write_json(json_path, {"extremes": ext, "seed_table_3_2": SEED_TABLE_3_2,
                           "body_and_equipment_mass": model.total_mass,
                           "segments": {s.name: {"mass": s.mass, "inertia": s.inertia, "length": s.length}
                                        for s in model.segments},
                           "frames": int(knee.t.size)}, overwrite=args.overwrite)
    print(f"knee extremes: shear {ext['shear_anterior']:.0f} N anterior / {ext['shear_posterior']:.0f} N posterior, "
          f"compression {ext['compression']:.0f} N, extensor moment {ext['extensor_moment']:.0f} N m "
          f"(Mössner, Tab. 3.2: 880 N, -2200 N, -790 N m)")
    print(f"wrote {json_path}, knee.csv, knee.png in {out}", file=sys.stderr)
    return 0
