"""Benchmark points of the dlt diagnosis: a recording with a hidden effect, written, diagnosed from
its folder, scored (:mod:`analysis.diagnosis.benchmark`)."""
from __future__ import annotations

import math
import time

from ..diagnosis.benchmark import DETECTABLE, diagnose_written, hidden_value, reported_limits, score_case
from ..fitting import FitError
from .hidden_effects import DESIGNS, LIBRARY, base_misfit, noise_free, value_for_strength, write_dlt_hidden_case


def distinguishable(design, effect: str, value: float, seed: int) -> bool:
    """Does every other applicable library effect leave a detectable misfit on the noise-free data?
    (camera_motion, a restriction, cannot lower a misfit and is not asked.)"""
    from .effects import EFFECTS

    exp = noise_free(design, effect, value, seed)
    for other in LIBRARY:
        e = EFFECTS[other]
        if other == effect or e.constrains or exp.applicable(e):
            continue
        try:
            fit = exp.fit([e])
        except FitError:        # an effect that cannot be fitted to these data does not mimic them
            continue
        if fit.rss / design.sigma ** 2 < DETECTABLE:
            return False
    return True


def run_dlt_case(point: dict) -> dict:
    """One case: ``effect`` (or None), ``strength`` (x noise) or ``value``, ``noise``, ``design``,
    ``seed``, ``sign`` and ``known_sigma``."""
    effect = point.get("effect") or None
    design = DESIGNS[point.get("design", "standard")]
    seed = int(point.get("seed", 0))
    t0 = time.perf_counter()
    if effect == "camera_motion":
        value = 0.0
    else:
        value = hidden_value(point, lambda e, s: value_for_strength(e, s, design=design, seed=seed,
                                                                   sign=point.get("sign", 1)))
    rms, n = base_misfit(design, effect, value, seed)
    # a restriction leaves nothing for other effects to explain on noise-free data: distinguishable by design
    sep = distinguishable(design, effect, value, seed) if effect and effect != "camera_motion" else True
    setup = time.perf_counter() - t0
    d, t_base = diagnose_written(lambda folder: write_dlt_hidden_case(
        folder, effect, value, design=design, noise=point.get("noise", "white"), seed=seed,
        known_sigma=bool(point.get("known_sigma", True))), time_base_fit=point.get("time_base_fit", True))
    parameter = {"lens_distortion": "k1[cam1]", "control_point_error": "offset_X[G23]",
                 "camera_sync": "dt[cam2]"}.get(effect)
    truth = value * 0.8 if effect == "control_point_error" else value
    # camera_motion leaves no base misfit on noise-free data (each frame is an exact pinhole): it is
    # detectable by design (the smoothing saves most of the 11 parameters per frame)
    return score_case(d, truth_effect=effect, in_library=effect in LIBRARY or effect is None,
                      parameter=parameter, value=-truth if effect == "control_point_error" else truth,
                      sigma=design.sigma, strength=rms / design.sigma, n=n, distinguishable=sep,
                      detectable=True if effect == "camera_motion" else None,
                      extra={"kind": "dlt", "noise": point.get("noise", "white"), "design": design.name,
                             "seed": seed, "setup_seconds": setup, "base_fit_seconds": t_base,
                             "requested_strength": point.get("strength"), "value": value,
                             "series": point.get("series"),
                             "choice": d.final.choices.get("control_point_error")})


def dlt_points(full: bool = True) -> list[dict]:
    """The benchmark's dlt points (``full=False``: the tests' subset)."""
    if not full:
        return [{"effect": "control_point_error", "strength": 0.5, "noise": "white", "design": "standard", "seed": 800},
                {"effect": "camera_motion", "noise": "white", "design": "standard", "seed": 801}]
    pts, seed = [], 820
    for effect, design in (("lens_distortion", "wide"), ("control_point_error", "standard")):
        for strength, noise in ((0.1, "white"), (0.3, "outliers"), (1.0, "white")):
            seed += 1
            pts.append({"effect": effect, "strength": strength, "noise": noise, "design": design, "seed": seed,
                        "sign": -1 if seed % 2 else 1})
    for noise, design in (("white", "standard"), ("outliers", "long")):
        seed += 1
        pts.append({"effect": "camera_motion", "noise": noise, "design": design, "seed": seed})
    for noise, design in (("white", "standard"), ("outliers", "wide"), ("white", "long")):
        seed += 1
        pts.append({"effect": None, "noise": noise, "design": design, "seed": seed})
    for effect in ("tangential", "leaning_post"):
        seed += 1
        pts.append({"effect": effect, "strength": 2.0, "noise": "white", "design": "wide", "seed": seed})
    pts += strength_series()
    return pts


#: the detection series: lens distortion by k1 on the wide lens, time offsets of camera 2 [s]
#: (50 fps: one frame is 20 ms) down to offsets too small to detect, and an unsteady frame clock
K1_SERIES = (-0.005, -0.01, -0.02, -0.05, -0.1, -0.2, -0.3)
DT_SERIES = (0.0005, 0.001, 0.0015, 0.002, 0.003, 0.004, 0.008)


def strength_series() -> list[dict]:
    pts, seed = [], 860
    for k1 in K1_SERIES:
        seed += 1
        pts.append({"effect": "lens_distortion", "value": k1, "noise": "white", "design": "wide", "seed": seed,
                    "series": "k1"})
    for dt in DT_SERIES:
        seed += 1
        pts.append({"effect": "camera_sync", "value": dt, "noise": "white", "design": "standard", "seed": seed,
                    "series": "dt"})
    seed += 1
    pts.append({"effect": "timing_jitter", "value": 0.008, "noise": "white", "design": "standard", "seed": seed})
    return pts


# -- the independent generator (analysis.dlt.independent: pinhole cameras, Brown-Conrady lens) ------------
INDEPENDENT_LIBRARY = ("lens_distortion", "control_point_error", "camera_sync")
INDEPENDENT_OUTSIDE = ("tangential", "leaning_post")
INDEPENDENT_PARAMETER = {"lens_distortion": "k1[cam1]", "control_point_error": "offset_X[{point}]",
                         "camera_sync": "dt[cam2]"}
#: first guesses and bounds of the secant of :func:`independent_value_for_strength` (k1 in focal lengths^-2,
#: offsets and lean in m, dt in s: within one frame interval at 50 fps; p1 = p2)
INDEPENDENT_PROBES = {"lens_distortion": -0.05, "control_point_error": 0.05, "camera_sync": 0.002,
                      "tangential": 0.002, "leaning_post": 0.05}
#: the recording (:data:`.independent.SCENES`) of each effect's cases: lens effects on the wide lens
INDEPENDENT_DESIGN = {"lens_distortion": "wide", "tangential": "wide"}
INDEPENDENT_LIMITS = {"lens_distortion": (-0.5, 0.5), "control_point_error": (-2.0, 2.0),
                      "camera_sync": (-0.019, 0.019), "tangential": (-0.05, 0.05), "leaning_post": (-2.0, 2.0)}


def independent_truth(effect: str | None, value: float, point: str | None = None):
    """The :class:`~analysis.dlt.independent.Truth` of ``effect`` at ``value``: k1 of both lenses; a survey
    ``value`` m off horizontally (0.8, 0.6) at ``point``; camera 2 ``value`` s late; p1 = p2 = ``value``;
    ``point`` moving ``value`` m along X over the recording."""
    from .independent import Truth

    if effect is None:
        return Truth()
    return {"lens_distortion": lambda: Truth(k1=value),
            "control_point_error": lambda: Truth(survey_point=point, survey_offset=(0.8 * value, 0.6 * value, 0.0)),
            "camera_sync": lambda: Truth(dt=value),
            "tangential": lambda: Truth(p1=value, p2=value),
            "leaning_post": lambda: Truth(lean_point=point, lean=value)}[effect]()


def independent_misfits(truth, seed: int, *, sigma: float, others: tuple[str, ...] = (),
                        scene=None) -> tuple[float, int, dict]:
    """(rms, n) of the base model fitted to the noise-free independent recording of ``truth`` and
    {effect: rss / sigma^2} of the base model plus each applicable effect of ``others`` (inf: its fit
    failed)."""
    import tempfile
    from pathlib import Path

    from ..diagnosis.engine import load_experiment
    from .effects import EFFECTS
    from .independent import SCENES, write_independent_case

    with tempfile.TemporaryDirectory(prefix="skisnow_bench_") as tmp:
        exp = load_experiment(write_independent_case(Path(tmp) / "case", scene or SCENES["standard"], truth,
                                                     noise_kind=None, seed=seed))
        fit = exp.fit([])
        lam = {}
        for other in others:
            e = EFFECTS[other]
            if e.constrains or exp.applicable(e):
                continue
            try:
                lam[other] = exp.fit([e]).rss / sigma ** 2
            except FitError:
                lam[other] = math.inf      # a model that cannot be fitted does not mimic the truth
    return fit.rms, fit.n, lam


def independent_value_for_strength(effect: str, strength: float, *, sigma: float, seed: int,
                                   point: str | None = None, scene=None) -> float:
    """The effect's value whose noise-free base misfit is ``strength`` x ``sigma``, within
    :data:`INDEPENDENT_LIMITS`: a first step proportional to the misfit (as
    :func:`~analysis.dlt.hidden_effects.value_for_strength`), then secants on log(misfit) against
    log(value) (the misfit grows faster than the value where the lens bends the image corners), kept
    inside the bracket of values found below and above the target (a geometric bisection when a secant
    leaves it; a misfit that is not finite counts as above), to 3 %; at its limit when the target lies
    beyond."""
    lo, hi = INDEPENDENT_LIMITS[effect]
    sign = 1.0 if INDEPENDENT_PROBES[effect] > 0 else -1.0
    top = hi if sign > 0 else -lo                       # the largest |value| allowed on the probe's side
    target = strength * sigma

    def misfit(a):
        m = independent_misfits(independent_truth(effect, sign * a, point), seed, sigma=sigma, scene=scene)[0]
        return m if math.isfinite(m) else math.inf

    below, above = (0.0, 0.0), (math.inf, math.inf)     # (|value|, misfit) bracketing the target
    a = abs(INDEPENDENT_PROBES[effect])
    prev = None
    for _ in range(8):
        m = misfit(a)
        if abs(m - target) < 0.03 * target:
            return sign * a
        if m < target:
            below = max(below, (a, m))
        else:
            above = min(above, (a, m))
        if m < target and a >= top:
            return sign * top
        if prev is not None and 0 < prev[1] < math.inf and 0 < m < math.inf and prev[0] != a:
            slope = max(math.log(m / prev[1]) / math.log(a / prev[0]), 0.2)
            nxt = a * (target / m) ** (1.0 / slope)
        else:
            nxt = a * target / m if 0 < m < math.inf else 0.5 * (below[0] + a)
        if not below[0] < nxt < above[0]:
            nxt = math.sqrt(below[0] * above[0]) if below[0] > 0 and above[0] < math.inf else \
                (2.0 * below[0] if above[0] == math.inf else 0.5 * above[0])
        prev, a = (a, m), min(nxt, top)
    return sign * a


def _scene(point: dict, design: str):
    """The recording of a point: its design (:data:`.independent.SCENES`), ``n_frames`` if given."""
    from dataclasses import replace

    from .independent import SCENES

    if design not in SCENES:
        raise ValueError(f"unknown design '{design}'; known: {sorted(SCENES)}")
    return replace(SCENES[design], n_frames=int(point["n_frames"])) if "n_frames" in point else SCENES[design]


def _independent_record(d, *, effect, role, parameter, value, sigma, strength, n, distinguishable, point,
                        t_setup, t_base, extra=()) -> dict:
    own = reported_limits(d).get(effect) if role == "library" else None
    return score_case(d, truth_effect=effect, in_library=role != "outside", parameter=parameter, value=value,
                      sigma=sigma, strength=strength, n=n, distinguishable=distinguishable,
                      extra={"kind": "dlt", "generator": "independent", "noise_kind": point["noise_kind"],
                             "design": point.get("design", "standard"), "seed": int(point["seed"]), "setup_seconds": t_setup,
                             "base_fit_seconds": t_base, "estimated_sigma": d.noise_rms, "true_sigma": sigma,
                             "role": role, "reported_limit": own["limit"] if own else None,
                             "suspicious": [s.reason for s in d.suspicions],
                             "confounded": [list(p) for p in getattr(d, "confounded", None) or []],
                             **dict(extra)})


def run_independent_null_case(point: dict) -> dict:
    """A no-effect recording of the independent generator under one kind of noise (``noise_kind``);
    scored as a false positive when an effect is named."""
    from ..diagnosis.benchmark_noise import check_noise_kind, true_sigma
    from .independent import Truth, write_independent_case

    kind, seed = check_noise_kind(point["noise_kind"]), int(point.get("seed", 0))
    scene = _scene(point, point.get("design", "standard"))
    sigma = true_sigma(kind, scene.sigma)
    d, t_base = diagnose_written(lambda folder: write_independent_case(folder, scene, Truth(), noise_kind=kind,
                                                                       seed=seed))
    return _independent_record(d, effect=None, role="none", parameter=None, value=0.0, sigma=sigma, strength=0.0,
                               n=d.base.n, distinguishable=True, point=point, t_setup=0.0, t_base=t_base)


def independent_null_points(per_kind: int = 50, seed: int = 5000) -> list[dict]:
    """``per_kind`` no-effect cases under each kind of noise, the kinds taking turns (a study cut short
    has as many cases of each), the standard and the wide recording (:data:`.independent.SCENES`) in turn."""
    from ..diagnosis.benchmark_noise import NOISE_KINDS

    return [{"noise_kind": nk, "design": ("standard", "wide")[i % 2], "seed": seed + 1000 * k + i}
            for i in range(per_kind) for k, nk in enumerate(NOISE_KINDS)]


def run_independent_case(point: dict) -> dict:
    """One case of the independent generator: ``effect`` (library or outside), ``strength`` (x the true
    noise sigma: the rms of the base model on the noise-free recording) or ``value``, ``noise_kind``,
    ``seed``.  Distinguishable: every other applicable library effect leaves rss >= DETECTABLE sigma^2 on
    the noise-free recording (an outside effect: every library effect)."""
    from ..diagnosis.benchmark_noise import check_noise_kind, true_sigma
    from .effects import EFFECTS
    from .independent import most_seen_point, write_independent_case

    effect, seed = point["effect"], int(point.get("seed", 0))
    design = point.get("design", INDEPENDENT_DESIGN.get(effect, "standard"))
    scene = _scene(point, design)
    kind = check_noise_kind(point["noise_kind"])
    role = "library" if effect in INDEPENDENT_LIBRARY else "outside"
    if role == "outside" and effect not in INDEPENDENT_OUTSIDE:
        raise ValueError(f"unknown effect '{effect}'; known: {INDEPENDENT_LIBRARY + INDEPENDENT_OUTSIDE}")
    sigma = true_sigma(kind, scene.sigma)
    t0 = time.perf_counter()
    pid = most_seen_point(scene, seed) if effect in ("control_point_error", "leaning_post") else None
    value = float(point["value"]) if "value" in point else independent_value_for_strength(
        effect, float(point["strength"]), sigma=sigma, seed=seed, point=pid, scene=scene)
    truth = independent_truth(effect, value, pid)
    others = tuple(e for e in EFFECTS if e != effect)
    rms, n, lam = independent_misfits(truth, seed, sigma=sigma, others=others, scene=scene)
    sep = all(v >= DETECTABLE for v in lam.values())
    t_setup = time.perf_counter() - t0
    d, t_base = diagnose_written(lambda folder: write_independent_case(folder, scene, truth, noise_kind=kind,
                                                                       seed=seed))
    parameter = INDEPENDENT_PARAMETER.get(effect, "").format(point=pid) or None
    # the parameter's true value: offset_X is the position from the images minus the survey
    true = {"control_point_error": -0.8 * value}.get(effect, value)
    return _independent_record(d, effect=effect, role=role, parameter=parameter, value=true, sigma=sigma,
                               strength=rms / sigma, n=n, distinguishable=sep, point=point, t_setup=t_setup,
                               t_base=t_base, extra={"design": design, "requested_strength": point.get("strength"), "value": value,
                                                     "point": pid, "other_lambda": lam})


def independent_points(per_cell: int = 1, seed: int = 9000) -> list[dict]:
    """Every library effect the generator writes and both outside effects at 3 and 10 x the noise, each
    under each kind of noise, ``per_cell`` seeds."""
    from ..diagnosis.benchmark_noise import NOISE_KINDS

    pts = []
    for effect in INDEPENDENT_LIBRARY + INDEPENDENT_OUTSIDE:
        for strength in (3.0, 10.0):
            for nk in NOISE_KINDS:
                for _ in range(per_cell):
                    pts.append({"effect": effect, "strength": strength, "noise_kind": nk, "seed": seed + len(pts)})
    return pts


# -- detection thresholds (benchmarks/bench_diagnosis.py --detection): no Jacobian, so a limit from lambda ------
def independent_detection_thresholds(design: str = "standard", seed: int = 7000) -> dict[str, float]:
    """{effect: c}: the likelihood-ratio statistic the engine needs to name each library effect (its p-value
    below alpha over the ranked effects, over the alternatives too, and ΔAIC < 0: :func:`.detection.lr_threshold`;
    effective parameters beyond the named ones counted as tested, :func:`.ranking.tested_parameters`),
    read off the first ranking of the diagnosis of a no-effect recording of ``design``."""
    from ..diagnosis.detection import lr_threshold
    from ..diagnosis.ranking import tested_parameters
    from .independent import Truth, write_independent_case

    d, _ = diagnose_written(lambda folder: write_independent_case(folder, _scene({}, design), Truth(), seed=seed),
                            time_base_fit=False)
    out = {}
    for row in d.ranking.rows:
        if row.effect.constrains:
            continue
        ki, kb = tested_parameters(d.ranking.current, row.model, row.effect)
        alternatives = int(row.model.fit.extra.get("alternatives", {}).get(row.id, 1))
        out[row.id] = lr_threshold(d.ranking.threshold / alternatives, ki, kb,
                                   int(round(row.model.n_parameters - d.ranking.current.n_parameters)))
    return out


def independent_lambda_limit(effect: str, c: float, *, seed: int, design: str) -> tuple[float, float, str | None]:
    """(value, lambda reached, point): the effect's value whose noise-free base misfit on the recording of
    ``seed`` is lambda = rss / sigma^2 = ``c`` (the noise-free likelihood ratio of the effect: it fits that
    recording exactly), by :func:`independent_value_for_strength` at strength sqrt(c / n)."""
    from .independent import Truth, most_seen_point

    scene = _scene({}, design)
    pid = most_seen_point(scene, seed) if effect == "control_point_error" else None
    _, n, _ = independent_misfits(Truth(), seed, sigma=scene.sigma, scene=scene)
    value = independent_value_for_strength(effect, math.sqrt(c / n), sigma=scene.sigma, seed=seed, point=pid,
                                           scene=scene)
    rms, n, _ = independent_misfits(independent_truth(effect, value, pid), seed, sigma=scene.sigma, scene=scene)
    return value, n * (rms / scene.sigma) ** 2, pid


def run_independent_detection_case(point: dict) -> dict:
    """``effect`` at ``factor`` x the value of lambda = ``c`` on this recording (:func:`independent_lambda_limit`:
    the limit of a diagnosis that had a Jacobian), white noise, ``design`` (default: the effect's of the
    independent cases), ``seed``."""
    from ..diagnosis.benchmark import detection_record
    from .independent import write_independent_case

    effect, factor, c = point["effect"], float(point["factor"]), float(point["c"])
    seed = int(point["seed"])
    design = point.get("design", INDEPENDENT_DESIGN.get(effect, "standard"))
    limit, lam, pid = independent_lambda_limit(effect, c, seed=seed, design=design)
    value = factor * limit
    truth = independent_truth(effect, value, pid)
    scene = _scene({}, design)
    rms, n, _ = independent_misfits(truth, seed, sigma=scene.sigma, scene=scene)
    d, _ = diagnose_written(lambda folder: write_independent_case(folder, scene, truth, seed=seed), time_base_fit=False)
    return detection_record(d, effect=effect, parameter=INDEPENDENT_PARAMETER[effect].format(point=pid),
                            value=value, limit=abs(limit), factor=factor,
                            extra={"kind": "dlt", "design": design, "seed": seed, "c": c, "lambda_at_limit": lam,
                                   "lambda": n * (rms / scene.sigma) ** 2, "point": pid, "signed_limit": limit})
