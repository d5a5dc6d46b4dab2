"""Speed of the batched DLT next to per-frame loops and OpenCV, measured in the same run.

    python benchmarks/bench_dlt.py [--quick]

Calibration: N systems of 10 control points each (Eq. 1.3), solved
- batched by analysis.dlt (stacked QR + SVD over all frames, TLS and LS),
- one frame at a time with numpy.linalg.svd (the same TLS, a Python loop),
- one frame at a time with OpenCV (cv2.SVDecomp for TLS, cv2.solve(..., DECOMP_SVD) for LS).
Reconstruction: points seen by two cameras (Eq. 1.4),
- batched by analysis.dlt (LS and TLS),
- cv2.triangulatePoints once per frame (moving cameras: a new pair of matrices every frame),
- cv2.triangulatePoints once for all points (fixed cameras: OpenCV's best case).
A whole recording (Calibrator + Reconstructor on Observations) is timed too.
Targets: >= 1e4 calibrations/s and >= 1e5 points/s on one core.
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.dlt import linear_calibration as cal                         # noqa: E402
from analysis.dlt import model, rig                               # noqa: E402
from analysis.dlt.calibrator import Calibrator                    # noqa: E402
from analysis.dlt.observations import Observations                # noqa: E402
from analysis.dlt.linear_reconstruction import reconstruct                  # noqa: E402
from analysis.dlt.reconstructor import Reconstructor              # noqa: E402
from analysis.dlt.scaling import Scaling                          # noqa: E402


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def best(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def synthetic_calibrations(N, P=10, noise=0.5, seed=0):
    rng = np.random.default_rng(seed)
    targets = np.stack([rng.uniform(0, 20, N), rng.uniform(-3, 3, N), rng.uniform(-2, 0, N)], axis=1)
    cam = rig.aim(np.array([10.0, 35.0, 5.0]), targets, field_width=10.0)
    XYZ = targets[:, None, :] + rng.uniform([-4, -3, -0.5], [4, 3, 1.5], size=(N, P, 3))
    uv, _ = cam.project(XYZ)
    return XYZ, uv + noise * rng.standard_normal(uv.shape), cam


def loop_numpy_tls(XYZ, xy):
    mask = np.ones(XYZ.shape[:2], bool)
    out = np.empty((XYZ.shape[0], 11))
    for n in range(XYZ.shape[0]):
        sc = Scaling.fit(XYZ[n:n + 1], xy[n:n + 1], mask[n:n + 1])
        A, r = cal.design(sc.objects(XYZ[n:n + 1]), sc.images(xy[n:n + 1]), mask[n:n + 1])
        C = np.concatenate([A[0], r[0][:, None]], axis=1)
        v = np.linalg.svd(C)[2][-1]
        out[n] = sc.unscale_dlt((-v[:11] / v[11])[None])[0]
    return out


def loop_opencv(XYZ, xy, cv2, method):
    mask = np.ones(XYZ.shape[:2], bool)
    sc = Scaling.fit(XYZ, xy, mask)                      # the same scaling, done once for all
    A, r = cal.design(sc.objects(XYZ), sc.images(xy), mask)
    out = np.empty((XYZ.shape[0], 11))
    for n in range(XYZ.shape[0]):
        if method == "tls":
            C = np.ascontiguousarray(np.concatenate([A[n], r[n][:, None]], axis=1))
            _, _, vt = cv2.SVDecomp(C)
            v = vt[-1]
            out[n] = -v[:11] / v[11]
        else:
            _, x = cv2.solve(A[n], r[n][:, None], flags=cv2.DECOMP_SVD)
            out[n] = x[:, 0]
    return sc.unscale_dlt(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes (a smoke run)")
    args = ap.parse_args(argv)
    try:
        import cv2
        cv2.setNumThreads(1)
    except ImportError:                                     # pragma: no cover
        cv2 = None
        log("opencv-python-headless not installed: OpenCV columns skipped")
    N = 2000 if args.quick else 20000
    n_loop = 300 if args.quick else 2000
    rows = []

    log(f"calibration: {N} systems of 10 control points ...")
    XYZ, xy, cam = synthetic_calibrations(N)
    truth = cam.dlt()
    t_tls, c = best(lambda: cal.calibrate(XYZ, xy))
    t_ls, c_ls = best(lambda: cal.calibrate(XYZ, xy, method="ls"))
    probe = XYZ[:, :3]
    acc = lambda b: float(np.sqrt(np.nanmean((model.project(b, probe) - model.project(truth, probe)) ** 2)))
    rows.append(("calibration, batched TLS (analysis.dlt)", N / t_tls, 1.0, acc(c.b)))
    rows.append(("calibration, batched LS (analysis.dlt)", N / t_ls, N / t_ls / (N / t_tls), acc(c_ls.b)))
    t_np, b_np = best(lambda: loop_numpy_tls(XYZ[:n_loop], xy[:n_loop]), repeat=1)
    rows.append(("calibration, loop numpy.linalg.svd TLS", n_loop / t_np, (n_loop / t_np) / (N / t_tls),
                 acc(np.concatenate([b_np, np.full((N - n_loop, 11), np.nan)]))))
    if cv2 is not None:
        for m in ("tls", "ls"):
            t_cv, b_cv = best(lambda: loop_opencv(XYZ[:n_loop], xy[:n_loop], cv2, m), repeat=1)
            rows.append((f"calibration, loop OpenCV {'SVDecomp TLS' if m == 'tls' else 'solve(DECOMP_SVD) LS'}",
                         n_loop / t_cv, (n_loop / t_cv) / (N / t_tls),
                         acc(np.concatenate([b_cv, np.full((N - n_loop, 11), np.nan)]))))

    M = 20000 if args.quick else 200000
    per_frame = 20
    F = M // per_frame
    log(f"reconstruction: {M} points, two cameras, {F} frames of {per_frame} points ...")
    XYZc, _, cam1 = synthetic_calibrations(F, P=per_frame, noise=0.0, seed=1)
    cam2 = rig.aim(np.array([-15.0, 20.0, 5.0]), XYZc.mean(axis=1), field_width=10.0)
    b1, b2 = cam1.dlt(), cam2.dlt()
    x1, _ = cam1.project(XYZc)
    x2, _ = cam2.project(XYZc)
    rng = np.random.default_rng(2)
    x1 = x1 + 0.5 * rng.standard_normal(x1.shape)
    x2 = x2 + 0.5 * rng.standard_normal(x2.shape)
    B = np.stack([np.repeat(b1, per_frame, 0), np.repeat(b2, per_frame, 0)], axis=1)
    XY = np.stack([x1.reshape(-1, 2), x2.reshape(-1, 2)], axis=1)
    Xt = XYZc.reshape(-1, 3)
    err = lambda X: float(np.sqrt(np.mean(np.sum((X - Xt) ** 2, axis=1))))
    t_rls, r_ls = best(lambda: reconstruct(B, XY))
    t_rtls, r_tls = best(lambda: reconstruct(B, XY, method="tls"))
    rows.append(("reconstruction, batched LS with residuals, precision, axis angles", M / t_rls, 1.0,
                 err(r_ls.XYZ)))
    t_bare, r_bare = best(lambda: reconstruct(B, XY, diagnostics=False))
    rows.append(("reconstruction, batched LS, solve only (analysis.dlt)", M / t_bare, (M / t_bare) / (M / t_rls),
                 err(r_bare.XYZ)))
    rows.append(("reconstruction, batched TLS (analysis.dlt)", M / t_rtls, (M / t_rtls) / (M / t_rls), err(r_tls.XYZ)))
    if cv2 is not None:
        P1, P2 = model.matrix_from_dlt(b1), model.matrix_from_dlt(b2)

        def cv_moving():
            out = np.empty((F, per_frame, 3))
            for f in range(F):
                h = cv2.triangulatePoints(P1[f], P2[f], np.ascontiguousarray(x1[f].T), np.ascontiguousarray(x2[f].T))
                out[f] = (h[:3] / h[3]).T
            return out.reshape(-1, 3)
        t_cvm, X_cvm = best(cv_moving, repeat=1)
        rows.append(("reconstruction, cv2.triangulatePoints per frame (moving cameras)", M / t_cvm,
                     (M / t_cvm) / (M / t_rls), err(X_cvm)))
        # fixed cameras: every point through frame 0's pair, in one call
        P1f, P2f = P1[0], P2[0]
        X0 = Xt
        u1 = (P1f @ np.c_[X0, np.ones(M)].T)
        u2 = (P2f @ np.c_[X0, np.ones(M)].T)
        u1 = (u1[:2] / u1[2]) + 0.5 * rng.standard_normal((2, M))
        u2 = (u2[:2] / u2[2]) + 0.5 * rng.standard_normal((2, M))
        t_cvs, h = best(lambda: cv2.triangulatePoints(P1f, P2f, u1, u2))
        t_ours_s, rs = best(lambda: reconstruct(np.stack([b1[0], b2[0]]), np.stack([u1.T, u2.T], axis=1),
                                                diagnostics=False))
        rows.append(("reconstruction, cv2.triangulatePoints one call (fixed cameras)", M / t_cvs,
                     (M / t_cvs) / (M / t_rls), err((h[:3] / h[3]).T)))
        rows.append(("reconstruction, batched LS solve only, fixed cameras (analysis.dlt)", M / t_ours_s,
                     (M / t_ours_s) / (M / t_rls), err(rs.XYZ)))

    frames = 200 if args.quick else 1000
    log(f"whole recording: grid field, {frames} frames, two cameras ...")
    rec = rig.make_recording(rig.grid_field(), n_frames=frames, fps=100.0, speed=2.0, noise_px=0.5)
    obs = Observations.from_recording(rec)
    t_cal, res = best(lambda: Calibrator().fit(obs), repeat=2)
    t_rec, rr = best(lambda: Reconstructor().reconstruct(obs, res), repeat=2)
    n_cal = res.frames.size
    rows.append(("recording: Calibrator.fit (grouping, residual table)", n_cal / t_cal, (n_cal / t_cal) / (N / t_tls),
                 res.control_rms_px))
    rows.append(("recording: Reconstructor.reconstruct", len(rr) / t_rec, (len(rr) / t_rec) / (M / t_rls), float("nan")))

    print(f"{'':72}{'per second':>14}{'ratio':>10}{'accuracy':>12}")
    print("ratio: against the first batched row of its group; accuracy: calibration RMS image error of\n"
          "three probe points (image units), reconstruction RMS 3-D error (m), recording rows: control RMS")
    for name, rate, ratio, a in rows:
        print(f"{name:72}{rate:14.4g}{ratio:10.3g}{a:12.4g}")
    print(f"targets: calibrations/s {N / t_tls:.3g} (>= 1e4: {'met' if N / t_tls >= 1e4 else 'NOT met'}), "
          f"points/s {M / t_rls:.3g} (>= 1e5: {'met' if M / t_rls >= 1e5 else 'NOT met'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
