"""The benchmark's goal table over all its studies: by generator and kind of noise (docs/diagnosis.md).

Every study of ``benchmarks/bench_diagnosis.py`` writes records (:func:`.benchmark.score_case`,
:func:`.benchmark.two_effect_record`).  This module puts them side by side, one row per generator
("ours": a case generator that integrates the library's own model at finer numerics;
"independent": one written again from the thesis's equations that imports no model code) and kind of
noise (:mod:`.benchmark_noise`; the main benchmark's AR(1) noise of rho 0.7 counts as ``ar``, its 2
outliers at 8-15 sigma as ``outliers``), with the columns and goals:

- right top-1: the true library effect ranks first against the base model, over the detectable and
  distinguishable library cases (goal >= 90 %);
- both of two: both hidden effects added, over the two-effect cases;
- false positives: an effect named in a no-effect case (goal <= 5 %);
- outside-library flagged: a detectable effect outside the library ends ``unexplained`` or with the
  ``unexplained`` flag of a suspicious stack (goal >= 90 %);
- final error / noise: the final rms over the true noise sigma where the right effect was named
  (goal <= 1.2): the share within 1.2 and the largest.

Definitions of detectable and distinguishable: :mod:`.benchmark`.
"""
from __future__ import annotations

from typing import Iterable, Mapping, Sequence

from .benchmark import RMS_TARGET
from .benchmark_noise import NOISE_KINDS

GOALS = {"top1": 0.90, "false_positives": 0.05, "outside_flagged": 0.90}
MAIN_NOISE = {"correlated": "ar"}            # the main benchmark's names of its noise kinds
# whose main-benchmark generator already imports no model code (closed-form circles, Eq. 4.10)
INDEPENDENT_BY_DEFAULT = {"turn_track"}


def generator(record: Mapping) -> str:
    g = record.get("generator")
    if g:
        return str(g)
    return "independent" if record.get("kind") in INDEPENDENT_BY_DEFAULT else "ours"


def noise_kind(record: Mapping) -> str:
    nk = record.get("noise_kind") or record.get("noise") or "white"
    return MAIN_NOISE.get(nk, nk)


def role(record: Mapping) -> str:
    """"two", "none", "library" or "outside"."""
    if "effects" in record and "both" in record:
        return "two"
    if record.get("role"):
        return str(record["role"])
    if record.get("truth", "none") == "none":
        return "none"
    return "library" if record.get("in_library") else "outside"


def _scored(r: Mapping) -> bool:
    return bool(r.get("detectable", True) and r.get("distinguishable", True))


def _flagged(r: Mapping) -> bool:
    return bool(r.get("unexplained")) or r.get("verdict") == "unexplained"


def _scored_in(records: Sequence[Mapping], kind: str) -> list[Mapping]:
    """The records of one role that a goal judges (library and outside cases: detectable, distinguishable)."""
    return [r for r in records if role(r) == kind and (kind in ("none", "two") or _scored(r))]


# the test of each goal on one record of the role it judges
GOAL_TESTS = {"top1": ("library", lambda r: r.get("first") == r.get("truth")),
              "false_positives": ("none", lambda r: r.get("missing_effect") is not None),
              "outside_flagged": ("outside", _flagged)}


def cell(records: Sequence[Mapping]) -> dict:
    """The figures of one row: each a (hits, cases) count, and the largest final error / noise."""
    out = {"cases": len(records)}
    for key, (kind, test) in GOAL_TESTS.items():
        judged = _scored_in(records, kind)
        out[key] = (sum(bool(test(r)) for r in judged), len(judged))
    two = _scored_in(records, "two")
    out["both_of_two"] = (sum(bool(r["both"]) for r in two), len(two))
    named = [r for r in _scored_in(records, "library") if r.get("verdict") == r.get("truth")]
    finals = [float(r["final_rms_sigma"]) for r in named]
    out["final_within"] = (sum(f <= RMS_TARGET for f in finals), len(finals))
    out["final_max"] = max(finals) if finals else None
    return out


def meets(c: Mapping) -> dict[str, bool | None]:
    """Each goal met (None: no cases for it in this row)."""
    def rate(key):
        hit, n = c[key]
        return hit / n if n else None
    out = {}
    for key, goal in GOALS.items():
        r = rate(key)
        out[key] = None if r is None else (r <= goal if key == "false_positives" else r >= goal)
    r = rate("final_within")
    out["final"] = None if r is None else r == 1.0
    return out


def rows(records: Iterable[Mapping], by_kind: bool = False) -> list[tuple[tuple, dict]]:
    """((generator, noise kind[, kind]), cell) in a fixed order."""
    groups: dict[tuple, list] = {}
    for r in records:
        key = (generator(r), noise_kind(r)) + ((r.get("kind", "?"),) if by_kind else ())
        groups.setdefault(key, []).append(r)
    order = {nk: i for i, nk in enumerate(NOISE_KINDS)}
    return [(k, cell(groups[k])) for k in sorted(groups, key=lambda k: (k[0] != "ours", order.get(k[1], 9), k[2:]))]


def _count(c, key, goal_met) -> str:
    hit, n = c[key]
    if not n:
        return "-"
    mark = "" if goal_met is None or goal_met else " (below goal)"
    return f"{hit} / {n} ({100.0 * hit / n:.0f} %){mark}"


def goal_table(records: Iterable[Mapping], by_kind: bool = False) -> str:
    """The table as Markdown (the Done-when table of docs/diagnosis.md)."""
    header = ["generator", "noise kind"] + (["kind"] if by_kind else []) + [
        "cases", "right top-1", "both of two", "false positives", "outside-library flagged",
        f"final error / noise (within {RMS_TARGET:g}; max)"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for key, c in rows(records, by_kind):
        ok = meets(c)
        final = "-" if not c["final_within"][1] else (
            f"{c['final_within'][0]} / {c['final_within'][1]}; {c['final_max']:.2f}"
            + ("" if ok["final"] else " (below goal)"))
        cells = list(key) + [str(c["cases"]), _count(c, "top1", ok["top1"]), _count(c, "both_of_two", None),
                             _count(c, "false_positives", ok["false_positives"]),
                             _count(c, "outside_flagged", ok["outside_flagged"]), final]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


MISS_TEXT = {"top1": lambda r: f"{r.get('truth')} ranked {r.get('first')} first, verdict {r.get('verdict')}",
             "false_positives": lambda r: f"no effect hidden, {r.get('missing_effect')} named",
             "outside_flagged": lambda r: f"{r.get('truth')} (outside) not flagged, verdict {r.get('verdict')}"}


def misses(records: Iterable[Mapping]) -> list[str]:
    """One line per scored case that misses its goal (for the text under the table)."""
    out = []
    for r in records:
        for key, (kind, test) in GOAL_TESTS.items():
            if _scored_in([r], kind) and bool(test(r)) == (key == "false_positives"):
                out.append(f"{r.get('kind')} {generator(r)} {noise_kind(r)} seed {r.get('seed')}: {MISS_TEXT[key](r)}")
    return out
