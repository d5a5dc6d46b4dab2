"""``skisnow dlt``: camera calibration and 3-D reconstruction (analysis.dlt).

    skisnow dlt calibrate CASE_DIR [--out DIR] [--json FILE] [options]
    skisnow dlt reconstruct CASE_DIR --json OUT.json [--csv OUT.csv] [--out DIR] [options]
    skisnow dlt synth OUT_DIR [--field grid|course] [--frames N] [--noise PX] ...
    skisnow dlt import CASE_DIR --xypts FILE --control FILE ...   (DLTdv / Argus files, dlt_import.py)
    skisnow dlt export POINTS.csv OUT-xyzpts.csv

Warnings (too few control points, a point seen by one camera, NaN, duplicates,
unknown cameras or frames) are printed and written to the JSON; the rest of
the recording is processed.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import add_parents_argument

DEFAULT_OUT = Path("skisnow-output")


def _ids(text: str | None) -> tuple[str, ...]:
    return tuple(t.strip() for t in text.split(",") if t.strip()) if text else ()


def _centres(items) -> dict:
    out = {}
    for item in items or ():
        try:
            cam, xy = item.split("=")
            x, y = (float(v) for v in xy.split(","))
        except ValueError:
            raise ValueError(f"--centre expects CAMERA=X,Y (image units), got {item!r}") from None
        out[cam] = (x, y)
    return out


def _image_size(text: str | None):
    if text is None:
        return None
    try:
        w, h = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--image-size expects W,H (image units), got {text!r}") from None
    if not (w > 0 and h > 0):
        raise ValueError(f"--image-size needs a positive width and height, got {text!r}")
    return (w, h)


def _calibration_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("calibration")
    g.add_argument("--method", choices=("tls", "ls"), default="tls", help="calibration solver (default: tls, as in the thesis)")
    g.add_argument("--scaling", choices=("hartley", "seed", "isotropic", "none"), default="hartley",
                   help="scaling of the calibration system (default: hartley, centroids and mean distances "
                        "sqrt(2) / sqrt(3), independent of the survey's units; 'seed': Mössner's scaling, Sec. 1.2.3)")
    g.add_argument("--min-points", type=int, default=6, help="control points needed per frame (>= 6)")
    g.add_argument("--exclude", metavar="IDS", help="control point ids not to use, comma separated")
    g.add_argument("--hatze", action="store_true", help="enforce the Hatze relation (Eq. 1.2) by Newton")
    g.add_argument("--distortion", choices=("k1", "k1k2"),
                   help="fit radial lens distortion per camera, shared by its frames, jointly with every frame's DLT")
    g.add_argument("--centre", action="append", metavar="CAM=X,Y",
                   help="distortion centre of a camera in image units, repeatable (default: the image centre "
                        "with --image-size; else estimated with k around the camera's median DLT principal "
                        "point, prior SD half the range of its digitized points; docs/dlt.md)")
    g.add_argument("--image-size", metavar="W,H",
                   help="image width and height in image units: the distortion centre defaults to W/2, H/2")
    g.add_argument("--centre-sd", type=float, metavar="PX",
                   help="estimate the distortion centres with k, Gaussian prior of this SD (image units) "
                        "around the given or default ones")
    g.add_argument("--smooth-dlt", action="store_true", help="smooth the DLT parameters over time (abstract 6.2)")
    g.add_argument("--dlt-lam", type=float, help="smoothing parameter of --smooth-dlt (default: GCV)")
    g.add_argument("--dlt-p", type=float, help="csaps-style p in (0, 1] instead of --dlt-lam")
    g.add_argument("--outliers", type=float, metavar="Z",
                   help="with --smooth-dlt: drop frames whose parameters are more than Z robust SDs off")
    g.add_argument("--cameras", metavar="NAMES",
                   help="the cameras to use, comma separated; others are reported and ignored "
                        "(a name not in the recording is an error)")
    g.add_argument("--frame-rate", type=float, help="frames per second (default: [known] frame_rate of the case)")
    g.add_argument("--sigma-px", type=float, help="digitization noise in image units (default: [noise] sigma_px)")


def register(subparsers) -> None:
    p = subparsers.add_parser("dlt", help="DLT camera calibration and 3-D reconstruction",
                              description="DLT for panned, tilted and zoomed cameras (Mössner, ch. 1, 3, 6.2).")
    sub = p.add_subparsers(dest="dlt_command", metavar="COMMAND")

    c = sub.add_parser("calibrate", help="calibrate every frame of every camera of a dlt case")
    c.add_argument("case", type=Path, help="case folder (docs/cases.md, kind dlt)")
    c.add_argument("--out", type=Path, help="output folder (default skisnow-output/dlt-calibrate/)")
    c.add_argument("--json", type=Path, help="write a JSON summary here")
    c.add_argument("--no-plots", action="store_true", help="do not write figures")
    _calibration_options(c)
    add_parents_argument(c)
    c.set_defaults(func=run_calibrate)

    r = sub.add_parser("reconstruct", help="calibrate and reconstruct landmarks and checkpoints")
    r.add_argument("case", type=Path, help="case folder (docs/cases.md, kind dlt)")
    r.add_argument("--json", type=Path, help="write the JSON report here (points, check, control_rms_px, warnings)")
    r.add_argument("--csv", type=Path, help="write the reconstructed points here")
    r.add_argument("--out", type=Path, help="output folder for tables and figures (default skisnow-output/dlt-reconstruct/)")
    r.add_argument("--no-plots", action="store_true", help="do not write figures")
    r.add_argument("--calibration", type=Path, help="use this calibration table (from dlt calibrate) instead of calibrating")
    g = r.add_argument_group("reconstruction")
    g.add_argument("--reconstruction", choices=("ls", "tls"), default="ls", help="solver of Eq. 1.4 (default ls)")
    g.add_argument("--refine", type=int, default=0, help="reweighting passes toward image-space least squares")
    g.add_argument("--smooth-images", nargs="?", const="all", choices=("all", "control", "landmarks"),
                   help="smooth the image coordinates over time first (abstract 6.2)")
    g.add_argument("--image-lam", type=float, help="smoothing parameter of --smooth-images (default: GCV)")
    g.add_argument("--image-p", type=float, help="csaps-style p instead of --image-lam")
    g.add_argument("--trajectory", choices=("cubic", "quintic"), help="smooth the 3-D trajectories")
    g.add_argument("--traj-lam", type=float, help="smoothing parameter of --trajectory (default: GCV)")
    g.add_argument("--traj-p", type=float, help="csaps-style p instead of --traj-lam (Mössner, Sec. 3.2.2: 0.999)")
    _calibration_options(r)
    add_parents_argument(r)
    r.set_defaults(func=run_reconstruct)

    s = sub.add_parser("synth", help="write a synthetic dlt case (pan/tilt/zoom cameras following a skier)")
    s.add_argument("out", type=Path, help="case folder to create")
    s.add_argument("--field", choices=("grid", "course"), default="grid",
                   help="grid: 7 x 22 m posts (Sec. 1.3.1); course: poles along a race course (Sec. 3.2.1)")
    s.add_argument("--frames", type=int, default=100)
    s.add_argument("--frame-rate", type=float, default=50.0)
    s.add_argument("--noise", type=float, default=0.5, help="digitization noise, image units (image 1000 x 750)")
    s.add_argument("--control", type=int, default=10, help="control points digitized per frame and camera")
    s.add_argument("--check", default="auto", help="checkpoint ids, comma separated ('auto': one near the path)")
    s.add_argument("--axis-angle-deg", type=float, default=80.0, help="angle between the optical axes")
    s.add_argument("--distortion", type=float, nargs="+", metavar="K", help="radial k1 [k2] of both cameras")
    s.add_argument("--static", action="store_true", help="cameras do not follow the skier")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--overwrite", action="store_true")
    s.set_defaults(func=run_synth)

    from .dlt_import import register_import
    register_import(sub)
    p.set_defaults(func=lambda args: (p.print_help(), 0)[1])


# -- building the analysis from the arguments ---------------------------------------------------

def _read(args):
    from analysis.dlt import read_dlt_case

    case = read_dlt_case(args.case, cameras=_ids(args.cameras) or None)
    rate = args.frame_rate or case.frame_rate
    sigma = args.sigma_px if args.sigma_px is not None else case.sigma_px
    for w in case.warnings:
        print(f"skisnow: note: {w}", file=sys.stderr)
    return case, rate, sigma


def _check_outputs(args) -> None:
    """The output paths the user named, checked before the calibration."""
    from ..output import check_file, check_folder

    if args.out is not None:
        check_folder(args.out, "--out", parents=args.parents)
    check_file(args.json, "--json", parents=args.parents)
    check_file(getattr(args, "csv", None), "--csv", parents=args.parents)


def _check_names(args, obs) -> None:
    """--exclude ids and --centre cameras must exist in the recording (a typo is an error)."""
    from . import refuse_unknown

    refuse_unknown("--exclude", _ids(args.exclude), obs.ids, "point", "the case")
    refuse_unknown("--centre", _centres(args.centre), obs.cameras, "camera", "the case")


def _calibrator(args, rate, sigma):
    from analysis.dlt import Calibrator, ParameterSmoothing

    smoothing = None
    if args.smooth_dlt:
        smoothing = ParameterSmoothing(lam=args.dlt_lam, p=args.dlt_p, outlier_threshold=args.outliers)
    elif args.dlt_lam is not None or args.dlt_p is not None or args.outliers is not None:
        raise ValueError("--dlt-lam, --dlt-p and --outliers need --smooth-dlt")
    return Calibrator(method=args.method, scaling=args.scaling, min_points=args.min_points,
                      exclude=_ids(args.exclude), distortion=args.distortion, centres=_centres(args.centre),
                      image_size=_image_size(args.image_size), centre_sd=args.centre_sd,
                      hatze=args.hatze, smoothing=smoothing, sigma_px=sigma, frame_rate=rate)


def _finish(report, args, out: Path, command: str) -> int:
    from analysis.dlt.plots import write_figures

    out.mkdir(parents=True, exist_ok=True)
    written = report.write_tables(out)
    if not args.no_plots:
        written += write_figures(report, out)
    if args.json:
        written.append(report.write_json(args.json))
    print(report.summary())
    for w in report.warnings[:20]:
        print(f"warning: {w}", file=sys.stderr)
    if len(report.warnings) > 20:
        print(f"warning: ... {len(report.warnings) - 20} more (all in the JSON report)", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in written))
    if not report.calibration.usable.any():
        print(f"skisnow: {command}: no frame could be calibrated", file=sys.stderr)
        return 1
    return 0


def run_calibrate(args) -> int:
    from analysis.dlt import analyse

    _check_outputs(args)
    case, rate, sigma = _read(args)
    obs = case.observations
    _check_names(args, obs)
    print(f"calibrating {len(obs)} observations, cameras {', '.join(obs.cameras)} ...", file=sys.stderr)
    report = analyse(obs, calibrator=_calibrator(args, rate, sigma), frame_rate=rate, reconstruct=False,
                     case_issues=case.issues)
    return _finish(report, args, args.out or DEFAULT_OUT / "dlt-calibrate", "calibrate")


def run_reconstruct(args) -> int:
    from analysis.dlt import ImageSmoothing, Reconstructor, TrajectorySmoothing, analyse, read_calibration_table
    from analysis.dlt.report import DLTReport

    _check_outputs(args)
    case, rate, sigma = _read(args)
    obs = case.observations
    _check_names(args, obs)
    traj = None
    if args.trajectory:
        traj = TrajectorySmoothing(degree=3 if args.trajectory == "cubic" else 5, lam=args.traj_lam, p=args.traj_p)
    recon = Reconstructor(method=args.reconstruction, refine=args.refine, trajectory=traj, frame_rate=rate,
                          sigma_px=sigma)
    images = None
    if args.smooth_images:
        images = ImageSmoothing(lam=args.image_lam, p=args.image_p, which=args.smooth_images)
    print(f"reconstructing from {len(obs)} observations, cameras {', '.join(obs.cameras)} ...", file=sys.stderr)
    if args.calibration:
        cal = read_calibration_table(args.calibration)
        rec = recon.reconstruct(obs, cal)
        report = DLTReport(calibration=cal, reconstruction=rec, issues=list(case.issues) + rec.issues,
                           options={"calibration": str(args.calibration), "reconstruction": recon.options()})
        report.calibration.residuals = _empty_residuals()   # a given table has no residuals
    else:
        report = analyse(obs, calibrator=_calibrator(args, rate, sigma), reconstructor=recon,
                         image_smoothing=images, frame_rate=rate, case_issues=case.issues)
    if args.csv:
        from analysis.cases import write_table
        write_table(args.csv, report.reconstruction.columns(), overwrite=True,
                    comments=["reconstructed points [m] (skisnow dlt reconstruct)"])
        print(f"wrote {args.csv}")
    return _finish(report, args, args.out or DEFAULT_OUT / "dlt-reconstruct", "reconstruct")


def _empty_residuals():
    import numpy as np

    from analysis.dlt.calibrator import ResidualTable

    e = np.zeros(0)
    o = np.zeros(0, dtype=object)
    return ResidualTable(frame=e.astype(int), camera=o, id=o, role=o, x=e, y=e, rx=e, ry=e, radius=e,
                         radius_norm=e, used=e.astype(bool), slot=e.astype(int))


def run_synth(args) -> int:
    from analysis.dlt import rig

    if args.field == "grid":
        field = rig.grid_field()
        cams = rig.two_cameras(args.axis_angle_deg, distance=35.0, follow=not args.static,
                               field_width=10.0 if not args.static else 30.0)
        check = ["G23"] if args.check == "auto" else list(_ids(args.check))
        speed, x0 = 10.0, 2.0
    else:
        field = rig.course_field()
        cams = rig.two_cameras(args.axis_angle_deg, distance=45.0, follow=not args.static,
                               field_width=14.0 if not args.static else 60.0)
        check = ["SL05"] if args.check == "auto" else list(_ids(args.check))
        speed, x0 = 20.0, 5.0
    dist = None
    if args.distortion:
        if len(args.distortion) > 2:
            raise ValueError("--distortion takes k1 and optionally k2")
        dist = {c.name: tuple(args.distortion) for c in cams}
    rec = rig.make_recording(field, cameras=cams, n_frames=args.frames, fps=args.frame_rate, speed=speed, x0=x0,
                             n_control=args.control, check_ids=check, noise_px=args.noise, distortion=dist,
                             seed=args.seed)
    folder = rec.to_case(args.out, overwrite=args.overwrite,
                         title=f"synthetic {args.field} recording, {args.frames} frames")
    print(f"wrote {folder} ({len(rec.images['frame'])} image points, cameras {', '.join(rec.camera_names)})")
    return 0
