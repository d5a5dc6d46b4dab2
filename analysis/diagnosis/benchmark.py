"""The hidden-effect benchmark: score diagnoses of cases whose truth is known, and sum up.

A domain provides a point function (top-level, importable by Dask workers) that
generates one case (with finer numerics than the fitted model), diagnoses it and
returns :func:`score_case`'s record.  :func:`run_benchmark` runs the points on
:func:`analysis.studies.run_points`; :func:`summarize` gives the benchmark's
figures (docs/diagnosis.md) and the confusion matrix.

Definitions (fixed before any run):

- strength: rms of the base model fitted to the noise-free data, in noise
  standard deviations;
- detectable: lambda = n strength^2 >= DETECTABLE (the noise-free data's base
  misfit, sum r^2 / sigma^2, a non-centrality of 16: a 4-sigma signal);
- distinguishable (library effects): every *other* library effect fitted to the
  noise-free data leaves lambda >= DETECTABLE; otherwise the case is
  "confounded by design" (penetration and a scaled radius at one edge angle).
  For an effect outside the library: every library effect leaves lambda >=
  DETECTABLE; otherwise a library effect reproduces it within the noise ("mimicked
  by design": the data cannot tell, and it is not scored as a test of "unexplained");
- "right effect first": the true effect tops the ranking against the base model;
- "no effect named": ``missing_effect`` is null;
- coverage: the truth inside the final model's 95 % interval of the parameter.
"""
from __future__ import annotations

import math
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

DETECTABLE = 16.0
RMS_TARGET = 1.2


def hidden_value(point: Mapping, calibrate: Callable[[str, float], float]) -> float:
    """The hidden effect's parameter of a point: its ``value``, else ``calibrate(effect, strength)``."""
    effect = point.get("effect")
    if not effect:
        return 0.0
    if "value" in point:
        return float(point["value"])
    return float(calibrate(effect, float(point.get("strength", 0.0))))


def diagnose_written(write: Callable[[Path], Any], experiment: Callable[[Path], Any] | None = None, *,
                     time_base_fit: bool = True):
    """Write a case into a temporary folder and diagnose it from there (``experiment(folder)``, default
    the registry's); returns (diagnosis, seconds of one base fit of the same case, or None without
    ``time_base_fit``: the fit is then not repeated)."""
    from .engine import diagnose, load_experiment

    with tempfile.TemporaryDirectory(prefix="skisnow_bench_") as tmp:
        folder = Path(tmp) / "case"
        write(folder)
        exp = experiment(folder) if experiment is not None else load_experiment(folder)
        d = diagnose(exp)
        if not time_base_fit:
            return d, None
        t0 = time.perf_counter()
        exp.fit([])
        return d, time.perf_counter() - t0


def score_case(d, *, truth_effect: str | None, in_library: bool, parameter: str | None, value: float,
               sigma: float, strength: float, n: int, distinguishable: bool = True,
               detectable: bool | None = None, extra: Mapping[str, Any] | None = None) -> dict:
    """One benchmark record from a diagnosis ``d`` and what was hidden in its data.  ``detectable``
    overrides the rule n strength^2 >= DETECTABLE (a restriction such as smooth camera motion leaves
    no base misfit on noise-free data)."""
    lam = n * strength ** 2
    est = d.final.global_estimates().get(parameter) if parameter else None
    rec = {"truth": truth_effect or "none", "in_library": bool(in_library),
           "strength": float(strength), "lambda": float(lam),
           "detectable": bool(lam >= DETECTABLE) if detectable is None else bool(detectable),
           "distinguishable": bool(distinguishable), "verdict": d.verdict, "missing_effect": d.missing_effect,
           "unexplained": bool(d.unexplained), "first": d.ranking.rows[0].id if d.ranking.rows else None,
           "ranking": d.ranking.ids(), "added": list(d.final.effects),
           "base_rms_sigma": d.base.rms / sigma, "final_rms_sigma": d.final.rms / sigma,
           "parameter": parameter, "true_value": value, "seconds": d.seconds, "outliers": len(d.outliers),
           "pairs": [list(p.effects) for p in d.ranking.pairs]}
    if est is not None:
        lo, hi = est.ci95
        rec.update(estimate=est.value, ci95_low=lo, ci95_high=hi,
                   covered=bool(math.isfinite(lo) and math.isfinite(hi) and lo <= value <= hi))
    rec.update(dict(extra or {}))
    return rec


def _frac(items: Sequence[bool]) -> tuple[int, int]:
    return sum(bool(i) for i in items), len(items)


def summarize(records: Sequence[Mapping]) -> dict:
    """The benchmark's figures over the records (each a count ``[hits, cases]``)."""
    lib = [r for r in records if r["in_library"] and r["truth"] != "none"]
    detectable = [r for r in lib if r["detectable"] and r["distinguishable"]]
    by_design = [r for r in lib if r["detectable"] and not r["distinguishable"]]
    none = [r for r in records if r["truth"] == "none"]
    outside = [r for r in records if not r["in_library"] and r["truth"] != "none"]
    outside_det = [r for r in outside if r["detectable"] and r["distinguishable"]]
    mimicked = [r for r in outside if r["detectable"] and not r["distinguishable"]]
    named_right = [r for r in detectable if r["verdict"] == r["truth"]]
    out = {
        "cases": len(records),
        "right_effect_first": _frac([r["first"] == r["truth"] for r in detectable]),
        "right_effect_named": _frac([r["verdict"] == r["truth"] for r in detectable]),
        "no_effect_named_in_no_effect_cases": _frac([r["missing_effect"] is None for r in none]),
        "none_verdict_in_no_effect_cases": _frac([r["verdict"] == "none" for r in none]),
        "outside_library_unexplained": _frac([r["verdict"] == "unexplained" for r in outside_det]),
        "outside_library_wrong_name": _frac([r["verdict"] not in ("unexplained", "none", "confounded", "noise_misdeclared")
                                             for r in outside_det]),
        "final_rms_within_1.2_noise": _frac([r["final_rms_sigma"] <= RMS_TARGET for r in named_right]),
        "parameter_covered": _frac([r.get("covered", False) for r in named_right if "covered" in r]),
        "outside_mimicked_by_library": _frac([r["verdict"] not in ("unexplained", "none", "confounded", "noise_misdeclared")
                                              for r in mimicked]),
        "confounded_by_design_reported": _frac([r["verdict"] == "confounded" for r in by_design]),
        "undetectable_library_cases": len([r for r in lib if not r["detectable"]]),
        "undetectable_named_wrong": _frac([r["missing_effect"] not in (None, r["truth"])
                                           for r in lib if not r["detectable"]]),
    }
    seconds: dict[str, list[float]] = {}
    for r in records:
        seconds.setdefault(r.get("kind", "?"), []).append(r["seconds"])
    out["seconds"] = {k: {"mean": sum(v) / len(v), "max": max(v), "n": len(v)} for k, v in seconds.items()}
    out["confusion"] = confusion(records)
    return out


def confusion(records: Sequence[Mapping]) -> dict[str, dict[str, int]]:
    """truth -> verdict -> count."""
    table: dict[str, Counter] = {}
    for r in records:
        truth = r["truth"] if r["in_library"] or r["truth"] == "none" else f"{r['truth']} (outside)"
        table.setdefault(truth, Counter())[r["verdict"]] += 1
    return {t: dict(c) for t, c in table.items()}


def format_summary(summary: Mapping) -> str:
    lines = [f"{summary['cases']} cases"]
    labels = {
        "right_effect_first": "right effect ranked first (detectable, distinguishable library cases)",
        "right_effect_named": "right effect named",
        "no_effect_named_in_no_effect_cases": "no effect named (no-effect cases)",
        "none_verdict_in_no_effect_cases": "verdict 'none' (no-effect cases)",
        "outside_library_unexplained": "effects outside the library -> 'unexplained' (detectable)",
        "outside_library_wrong_name": "effects outside the library given a library name",
        "outside_mimicked_by_library": "outside effects a library effect reproduces (design) -> a library name",
        "final_rms_within_1.2_noise": "final rms within 1.2 x noise (right effect named)",
        "parameter_covered": "true parameter inside the 95 % interval (right effect named)",
        "confounded_by_design_reported": "confounded by design -> verdict 'confounded'",
        "undetectable_named_wrong": "undetectable library cases given a wrong name",
    }
    for key, text in labels.items():
        hit, n = summary[key]
        pct = f"{100.0 * hit / n:5.1f} %" if n else "   -  "
        lines.append(f"  {text:<76s} {hit:3d} / {n:3d}  {pct}")
    lines.append(f"  undetectable library cases (lambda < {DETECTABLE:g}): {summary['undetectable_library_cases']}")
    for kind, t in summary["seconds"].items():
        lines.append(f"  time per case ({kind}): mean {t['mean']:.1f} s, max {t['max']:.1f} s over {t['n']}")
    lines.append("")
    lines.append(confusion_text(summary["confusion"]))
    return "\n".join(lines)


def confusion_text(table: Mapping[str, Mapping[str, int]]) -> str:
    cols = sorted({v for row in table.values() for v in row}, key=lambda c: (c in ("confounded", "unexplained"), c))
    truths = sorted(table, key=lambda t: (t != "none", "(outside)" in t, t))
    w = max([len(t) for t in truths] + [10])
    head = "truth \\ verdict".ljust(w) + "  " + "  ".join(c[:16].rjust(16) for c in cols)
    rows = [head]
    for t in truths:
        rows.append(t.ljust(w) + "  " + "  ".join(str(table[t].get(c, 0)).rjust(16) for c in cols))
    return "\n".join(rows)


def run_benchmark(function: Callable[[dict], dict], points: Sequence[Mapping], *, workers: int | None = None,
                  progress: bool = True, folder=None):
    """Run the points on :func:`analysis.studies.run_points`; returns (records, failures, run result)."""
    from ..studies import run_points

    result = run_points(function, points, workers=workers, progress=progress, folder=folder,
                        label="diagnosis benchmark")
    records = [r.outputs for r in result.records if r.ok]
    failures = [(r.index, r.reason) for r in result.records if not r.ok]
    return records, failures, result


def false_positive_table(records: Sequence[Mapping]) -> str:
    """The no-effect study by kind of case and of noise: cases, effects named (false positives),
    verdicts, and the estimated noise against the true one."""
    from .tables import text_grid

    rows = []
    keys = sorted({(r["kind"], r.get("generator", "ours"), r.get("noise_kind", "white")) for r in records})
    for kind, gen, noise in keys:
        rs = [r for r in records if (r["kind"], r.get("generator", "ours"), r.get("noise_kind", "white"))
              == (kind, gen, noise)]
        fp = sum(r["missing_effect"] is not None for r in rs)
        verdicts = Counter(r["verdict"] for r in rs)
        est = [r["estimated_sigma"] / r["true_sigma"] for r in rs if r.get("estimated_sigma") and r.get("true_sigma")]
        said = verdicts.get("noise_misdeclared", 0)
        outliers = sum(r.get("outliers", 0) for r in rs)
        rows.append([kind, gen, noise, str(len(rs)), f"{fp} ({100.0 * fp / max(len(rs), 1):.0f} %)",
                     f"{said} ({100.0 * said / max(len(rs), 1):.0f} %)",
                     ", ".join(f"{v} {c}" for v, c in verdicts.most_common()), str(outliers),
                     f"{sum(est) / len(est):.2f}" if est else "-"])
    return text_grid(["kind", "generator", "noise kind", "cases", "false positives", "noise_misdeclared",
                      "verdicts", "outliers left out", "noise used / true"], rows)


# -- detection limits and two effects at once (benchmarks/bench_diagnosis.py --detection / --two-effects) --
def reported_limits(d) -> dict[str, dict]:
    """{effect: {"limit", "at"}}: the detection limit of each effect's first parameter that the diagnosis
    ``d`` reports (``d.detection_limits``), and the values of parameters undefined at the null it was
    computed at (v_crit [m/s])."""
    return {x.effect: {"limit": x.parameters[0].limit, "at": dict(x.parameters[0].at)}
            for x in d.detection_limits if x.parameters}


def detection_record(d, *, effect: str, parameter: str, value: float, limit: float, factor: float,
                     null: float = 0.0, extra: Mapping[str, Any] | None = None) -> dict:
    """One case of an effect at ``factor`` x its detection ``limit`` (reported by the diagnosis of the same
    design without it): named, significant in the first ranking (its likelihood ratio and p-value there, the
    per-effect level), anything named, the limit it reports (and where: a parameter undefined at the null)."""
    row = next((r for r in d.ranking.rows if r.id == effect), None)
    own = reported_limits(d).get(effect)
    rec = {"effect": effect, "parameter": parameter, "value": float(value), "null": float(null), "limit": float(limit),
           "factor": float(factor), "verdict": d.verdict, "named": d.missing_effect == effect,
           "in_final": effect in d.final.effects, "anything_named": d.missing_effect is not None,
           "significant": bool(row is not None and d.ranking.significant(row)),
           "reported_limit": own["limit"] if own else None,
           "reported_at": own["at"] if own else None,
           "lr": None if row is None else float(row.lr), "p_value": None if row is None else float(row.p_value),
           "level": float(d.ranking.threshold), "seconds": d.seconds}
    rec.update(dict(extra or {}))
    return rec


def detection_table(records: Sequence[Mapping]) -> str:
    """Rates by effect and factor x limit: significant, named right, anything named; and the share of
    cases not found whose true strength lies below the limit they report.  A limit that differs between the
    cases (one per recording) is given as its median (range)."""
    from .tables import text_grid

    rows = []
    for key in sorted({(r["kind"], r["effect"], r["factor"]) for r in records}):
        rs = [r for r in records if (r["kind"], r["effect"], r["factor"]) == key]
        n = len(rs)
        pct = lambda k: f"{sum(bool(r[k]) for r in rs)}/{n}"  # noqa: E731
        missed = [r for r in rs if not r["in_final"] and r["reported_limit"] is not None]
        below = sum(abs(r["value"] - r.get("null", 0.0)) < r["reported_limit"] for r in missed)
        limits = sorted(r["limit"] for r in rs)
        limit = f"{limits[0]:.3g}" if limits[0] == limits[-1] else \
            f"{limits[len(limits) // 2]:.3g} ({limits[0]:.3g}-{limits[-1]:.3g})"
        rows.append([key[0], key[1], f"{key[2]:g}", limit, pct("significant"), pct("named"),
                     pct("anything_named"), f"{below}/{len(missed)}"])
    return text_grid(["kind", "effect", "x limit", "limit", "significant", "named right", "anything named",
                      "not found: truth below its limit"], rows)


def two_effect_record(d, *, truth: Mapping[str, float], effects: Sequence[str], stronger: str | None,
                      extra: Mapping[str, Any] | None = None) -> dict:
    """One case with two hidden effects: both added, the ``stronger`` (larger noise-free misfit alone) first,
    every true parameter inside the final 95 % interval."""
    est = d.final.global_estimates()
    cover = {k: bool(k in est and est[k].ci95[0] <= v <= est[k].ci95[1]) for k, v in truth.items()}
    added = list(d.final.effects)
    rec = {"effects": list(effects), "added": added, "verdict": d.verdict,
           "both": sorted(added[:2]) == sorted(effects) and len(added) == 2,
           "first": added[0] if added else None, "stronger": stronger,
           "in_order": bool(added and stronger is not None and added[0] == stronger),
           "covered": all(cover.values()) and sorted(added) == sorted(effects), "coverage": cover,
           "final_rms_sigma": d.final.rms / d.noise_rms, "consistent": d.final.consistent, "seconds": d.seconds}
    rec.update(dict(extra or {}))
    return rec


def two_effect_table(records: Sequence[Mapping]) -> str:
    from .tables import text_grid

    rows = []
    key = lambda r: (r["kind"], r.get("noise_kind", "white"))  # noqa: E731
    for kind, noise in sorted({key(r) for r in records}):
        rs = [r for r in records if key(r) == (kind, noise)]
        n = len(rs)
        cnt = lambda k: f"{sum(bool(r[k]) for r in rs)}/{n}"  # noqa: E731
        firsts = Counter(r["first"] for r in rs)
        rows.append([kind, noise, " + ".join(rs[0]["effects"]), str(n), cnt("both"), cnt("in_order"), cnt("covered"),
                     ", ".join(f"{k} {v}" for k, v in firsts.most_common()),
                     f"{max(r['final_rms_sigma'] for r in rs):.2f}"])
    return text_grid(["kind", "noise kind", "effects", "cases", "both found", "stronger first", "all intervals cover",
                      "added first", "final rms / noise (max)"], rows)
