"""The pictures of a sweep, described as small tables (``[[plots]]`` in SPEC.toml).

Kinds (keys in brackets are optional):

- ``scatter``: ``x``, ``y`` [``by``: one colour per value of this column;
  ``reference``: reference curves the model names, e.g. Howe's r_hard];
- ``boundary``: ``x``, ``y``, ``flag`` (a bool output such as ``skid``): the
  points with and without the flag over the (x, y) plane and, for each value of
  ``y``, the switch between them (:func:`switch_points`) [``band = [lo, hi]``
  with ``band_label``: a range to compare with, e.g. Brown's 40 to 70 deg];
  both kinds take [``logx``, ``logy``: logarithmic axes];
- ``sobol``: ``output``: first-order and total Sobol indices with their 95 %
  bootstrap intervals (saltelli designs).

Every kind takes [``title``, ``name``: the PNG's file name without ``.png``].
Figures are PNG files drawn with matplotlib's Agg backend.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

KEYS = {
    "scatter": ({"x", "y"}, {"by", "reference", "logx", "logy"}),
    "boundary": ({"x", "y", "flag"}, {"band", "band_label", "logx", "logy"}),
    "sobol": ({"output"}, set()),
}
COMMON = {"kind", "title", "name"}


def check_plot(desc: Mapping[str, Any], columns: Sequence[str],
               references: Mapping[str, Callable] | None = None) -> str | None:
    """What is wrong with the plot description ``desc``, or ``None``."""
    kind = desc.get("kind")
    if kind not in KEYS:
        return f"kind must be one of {sorted(KEYS)}, got {kind!r}"
    required, optional = KEYS[kind]
    missing = sorted(required - set(desc))
    if missing:
        return f"a {kind} plot needs {missing}"
    unknown = sorted(set(desc) - required - optional - COMMON)
    if unknown:
        return f"unknown key(s) {unknown} for a {kind} plot; allowed: {sorted(required | optional | COMMON)}"
    for key in ("x", "y", "by", "flag", "output"):
        if key in desc and desc[key] not in columns:
            return f"{key} = {desc[key]!r} is not a column of the results; columns: {list(columns)}"
    if "reference" in desc and desc["reference"] not in (references or {}):
        return f"reference {desc['reference']!r} is not offered by the model; it offers {sorted(references or {})}"
    band = desc.get("band")
    if band is not None and (not isinstance(band, list) or len(band) != 2 or not band[0] < band[1]):
        return f"band must be [low, high] with low < high, got {band!r}"
    return None


def plot_name(desc: Mapping[str, Any]) -> str:
    if desc.get("name"):
        return str(desc["name"])
    if desc["kind"] == "sobol":
        return f"sobol_{desc['output']}"
    return f"{desc['kind']}_{desc['y']}_vs_{desc['x']}"


def switch_points(x: Sequence[float], y: Sequence, flag: Sequence[bool], *,
                  max_groups: int = 12) -> list[tuple[Any, float, float]]:
    """For each value of ``y``: (y, highest x without the flag, lowest x with it).

    Only groups where the flag switches once along x (all unflagged points below
    all flagged ones) are returned; the switch lies between the two x values.
    With more than ``max_groups`` distinct numeric y values (a random design),
    y is cut into ``max_groups`` equal bins named by their centres.
    """
    rows = [(float(xi), yi, bool(fi)) for xi, yi, fi in zip(x, y, flag)
            if xi is not None and yi is not None and fi is not None]
    distinct = sorted({yi for _, yi, _ in rows}, key=str)
    if len(distinct) > max_groups and all(isinstance(v, (int, float)) for v in distinct):
        lo, hi = min(distinct), max(distinct)
        width = (hi - lo) / max_groups
        rows = [(xi, lo + width * (min(int((yi - lo) / width), max_groups - 1) + 0.5), fi)
                for xi, yi, fi in rows]
    groups: dict[Any, list[tuple[float, bool]]] = {}
    for xi, yi, fi in rows:
        groups.setdefault(yi, []).append((xi, fi))
    found = []
    for yi in sorted(groups):
        below = [xi for xi, fi in groups[yi] if not fi]
        above = [xi for xi, fi in groups[yi] if fi]
        if below and above and max(below) < min(above):
            found.append((yi, max(below), min(above)))
    return found


def draw(desc: Mapping[str, Any], columns: Mapping[str, list], folder: str | Path, *,
         references: Mapping[str, Callable] | None = None, sensitivity: Mapping[str, Any] | None = None,
         units: Mapping[str, str] | None = None) -> Path:
    """Draw the plot ``desc`` from the results ``columns`` into ``folder``/<name>.png."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    units = units or {}

    def label(name: str) -> str:
        return f"{name} [{units[name]}]" if units.get(name) else name

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    kind = desc["kind"]
    if kind == "scatter":
        _scatter(ax, desc, columns, references or {})
        ax.set_xlabel(label(desc["x"]))
        ax.set_ylabel(label(desc["y"]))
    elif kind == "boundary":
        _boundary(ax, desc, columns)
        ax.set_xlabel(label(desc["x"]))
        ax.set_ylabel(label(desc["y"]))
    else:
        _sobol(ax, desc, (sensitivity or {}).get(desc["output"]))
    ax.set_title(desc.get("title") or _default_title(desc))
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path = Path(folder) / f"{plot_name(desc)}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _default_title(desc):
    if desc["kind"] == "scatter":
        return f"{desc['y']} against {desc['x']}"
    if desc["kind"] == "boundary":
        return f"{desc['flag']} over {desc['x']} and {desc['y']}"
    return f"Sobol indices of {desc['output']}"


def _rows(columns, *names):
    return [i for i in range(len(columns[names[0]])) if all(columns[n][i] is not None for n in names)]


def _scatter(ax, desc, columns, references):
    x, y, by = desc["x"], desc["y"], desc.get("by")
    rows = _rows(columns, x, y)
    groups: dict[Any, list[int]] = {}
    for i in rows:
        groups.setdefault(columns[by][i] if by else None, []).append(i)
    for value in sorted(groups, key=str):
        idx = groups[value]
        ax.plot([columns[x][i] for i in idx], [columns[y][i] for i in idx], "o", ms=4, alpha=0.8,
                label=None if by is None else f"{by} = {value}")
    if desc.get("reference"):
        for rx, ry, text in references[desc["reference"]](columns):
            ax.plot(rx, ry, "-", lw=1.2, label=text)
    failed = len(columns[x]) - len(rows)
    if failed:
        ax.text(0.99, 0.01, f"{failed} point(s) without a value not shown", transform=ax.transAxes,
                ha="right", va="bottom", fontsize=8, color="0.4")
    _log_axes(ax, desc)
    if by or desc.get("reference"):
        ax.legend(fontsize=8)


def _boundary(ax, desc, columns):
    x, y, flag = desc["x"], desc["y"], desc["flag"]
    rows = _rows(columns, x, y, flag)
    for value, marker, colour in ((False, "o", "tab:blue"), (True, "x", "tab:red")):
        idx = [i for i in rows if bool(columns[flag][i]) is value]
        ax.plot([columns[x][i] for i in idx], [columns[y][i] for i in idx], marker, color=colour, ms=4,
                label=f"{flag} = {str(value).lower()} ({len(idx)})")
    switch = switch_points([columns[x][i] for i in rows], [columns[y][i] for i in rows],
                           [columns[flag][i] for i in rows])
    if switch:
        ax.plot([0.5 * (lo + hi) for _, lo, hi in switch], [yi for yi, _, _ in switch], "ks-", lw=1.5, ms=4,
                label="switch")
    if desc.get("band"):
        lo, hi = desc["band"]
        ax.axvspan(lo, hi, color="0.85", zorder=0, label=desc.get("band_label", f"{lo} to {hi}"))
    _log_axes(ax, desc)
    ax.legend(fontsize=8)


def _log_axes(ax, desc):
    if desc.get("logx"):
        ax.set_xscale("log")
    if desc.get("logy"):
        ax.set_yscale("log")


def _sobol(ax, desc, indices):
    if indices is None:
        ax.text(0.5, 0.5, f"no Sobol indices of {desc['output']}", ha="center", transform=ax.transAxes)
        return
    names = list(indices.parameters)
    pos = range(len(names))
    ax.bar([p - 0.2 for p in pos], indices.S1, 0.4, yerr=indices.S1_conf, capsize=3, label="S1 (first order)")
    ax.bar([p + 0.2 for p in pos], indices.ST, 0.4, yerr=indices.ST_conf, capsize=3, label="ST (total)")
    ax.set_xticks(list(pos))
    ax.set_xticklabels(names, rotation=20)
    ax.set_ylabel(f"Sobol index of {desc['output']}")
    ax.legend(fontsize=8)
