"""Pictures of a diagnosis (matplotlib, Agg): data and models, residuals against the
signature features, the ranking, the error ladder, parameter intervals, profiles."""
from __future__ import annotations

import io
import math

import numpy as np


def _figure(width: float = 9.0, height: float = 4.0):
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def png_bytes(fig) -> bytes:
    """The figure as PNG, drawn once: ``fig.savefig`` draws a figure with a layout engine twice
    (a dry run first), which costs a third of the demo's report; the pixels are the same."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    buf = io.BytesIO()
    FigureCanvasAgg(fig).print_png(buf)
    return buf.getvalue()


def display_scale(unit: str, values) -> tuple[float, str]:
    """(factor, unit) that shows small lengths in mm."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if unit == "m" and v.size and np.max(np.abs(v)) < 0.2:
        return 1e3, "mm"
    return 1.0, unit


def data_figure(diagnosis):
    """The measured data with the base and the final model (the experiment draws it)."""
    fits = [diagnosis.base] if diagnosis.final is diagnosis.base else [diagnosis.base, diagnosis.final]
    fig = _figure(10.0, 4.2)
    return fig if diagnosis.experiment.plot_data(fig, fits) else None


def signature_features(diagnosis) -> list[str]:
    """The order feature and every candidate's signature feature, in that order (unique)."""
    exp = diagnosis.experiment
    names = [exp.order_feature] if exp.order_feature else []
    for e in diagnosis.candidates:
        if e.signature and e.signature not in names:
            names.append(e.signature)
    return names


def residual_figure(diagnosis):
    """Residuals of the base (top) and final (bottom) model against each signature feature,
    with means in bins of the feature (+-2 standard errors)."""
    exp = diagnosis.experiment
    models = [diagnosis.base] if diagnosis.final is diagnosis.base else [diagnosis.base, diagnosis.final]
    feats = [exp.features(m.values, m.effect_objects) for m in models]
    names = [n for n in signature_features(diagnosis) if all(n in f for f in feats)]
    if not names:
        return None
    factor, unit = display_scale(exp.unit, np.concatenate([m.residuals for m in models]))
    units = getattr(exp, "FEATURE_UNITS", {})
    fig = _figure(3.0 * len(names) + 1.0, 2.6 * len(models) + 0.4)
    axes = np.atleast_2d(fig.subplots(len(models), len(names), squeeze=False))
    groups = np.asarray(exp.groups)
    # one colour per series, cycling through ten: drawn one call per colour (a dlt recording has
    # thousands of series)
    _, first, inverse = np.unique(groups, return_index=True, return_inverse=True)
    colour = np.argsort(np.argsort(first))[inverse.ravel()] % 10
    sigma = diagnosis.noise_rms * factor
    for i, (m, f) in enumerate(zip(models, feats)):
        r = m.residuals * factor
        for j, name in enumerate(names):
            ax = axes[i, j]
            x = np.asarray(f[name], dtype=float)
            for k in range(10):
                sel = (colour == k) & m.mask
                if sel.any():
                    ax.plot(x[sel], r[sel], ".", ms=3, color=f"C{k}", alpha=0.7)
            out = ~m.mask
            if out.any():
                ax.plot(x[out], r[out], "x", color="r", ms=5, label="left out")
            if _constant_per_series(x, groups):
                _per_series_rms(ax, x, r, groups, m.mask)
            else:
                _binned(ax, x[m.mask], r[m.mask])
            ax.axhspan(-2 * sigma, 2 * sigma, color="0.9", zorder=0)
            ax.axhline(0, color="0.5", lw=0.6)
            if i == len(models) - 1:
                ax.set_xlabel(f"{name} [{units.get(name, '')}]" if units.get(name) else name)
            if j == 0:
                ax.set_ylabel(f"{m.label}\nresidual [{unit}]", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.suptitle(f"residuals: {exp.measured}\ngrey: +-2 sigma of the noise; black: bin means +-2 standard "
                 "errors (+- each series' rms for a feature constant along a series)", fontsize=8)
    return fig


def _constant_per_series(x, groups) -> bool:
    """Is the feature constant within every series (NaN: components without this feature, ignored)?"""
    ok = np.isfinite(x)
    _, code = np.unique(groups[ok], return_inverse=True)
    code = code.ravel()
    lo = np.full(code.max() + 1 if code.size else 0, np.inf)
    hi = np.full_like(lo, -np.inf)
    np.minimum.at(lo, code, x[ok])
    np.maximum.at(hi, code, x[ok])
    return bool(np.all(hi == lo))


def _per_series_rms(ax, x, r, groups, mask):
    """For a feature that is constant within each series (edge angle): +- the series' rms."""
    sel = mask & np.isfinite(x)
    if not sel.any():
        return
    _, first, code = np.unique(groups[sel], return_index=True, return_inverse=True)
    code = code.ravel()
    v = np.sqrt(np.bincount(code, weights=r[sel] ** 2) / np.bincount(code))
    xs = x[sel][first]
    ax.plot(np.repeat(xs, 2), np.stack([-v, v], axis=1).ravel(), "kd", ms=4)


def _binned(ax, x, r, bins: int = 8):
    ok = np.isfinite(x)
    x, r = x[ok], r[ok]
    if x.size < 2 * bins or np.ptp(x) == 0:
        return
    edges = np.unique(np.quantile(x, np.linspace(0, 1, bins + 1)))
    if edges.size < 3:
        return
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2)
    centres, means, errs = [], [], []
    for b in range(edges.size - 1):
        sel = idx == b
        if sel.sum() >= 2:
            centres.append(float(np.mean(x[sel])))
            means.append(float(np.mean(r[sel])))
            errs.append(2 * float(np.std(r[sel], ddof=1)) / math.sqrt(sel.sum()))
    ax.errorbar(centres, means, yerr=errs, color="k", lw=1.2, capsize=2)


def ranking_figure(ranking):
    """ΔAIC of every ranked effect (significant ones filled)."""
    rows = ranking.rows
    if not rows:
        return None
    fig = _figure(6.0, 0.5 + 0.45 * len(rows))
    ax = fig.subplots()
    y = np.arange(len(rows))[::-1]
    d = np.array([r.delta_aic for r in rows])
    colours = ["C3" if ranking.significant(r) else "0.7" for r in rows]
    ax.barh(y, d, color=colours)
    ax.set_yticks(y, [r.id for r in rows])
    ax.axvline(0, color="k", lw=0.6)
    if np.any(np.abs(d) > 50):
        ax.set_xscale("symlog", linthresh=10)
    ax.set_xlabel(f"ΔAIC against {ranking.current.label} (red: significant)")
    return fig


def ladder_figure(diagnosis):
    """rms after each rung (bars), leave-one-out rms (dots) and the noise level (line)."""
    rungs = diagnosis.rungs
    exp = diagnosis.experiment
    rms = np.array([r.model.rms for r in rungs])
    factor, unit = display_scale(exp.unit, rms)
    fig = _figure(1.8 + 1.4 * len(rungs), 3.2)
    ax = fig.subplots()
    x = np.arange(len(rungs))
    ax.bar(x, rms * factor, color=["0.6"] + ["C0"] * (len(rungs) - 1))
    loo = [r.model.loo_rms for r in rungs]
    if all(v is not None for v in loo):
        ax.plot(x, np.array(loo) * factor, "ko", ms=4, label="leave-one-out rms")
    for i, rung in enumerate(rungs):
        for a in rung.alternatives:     # the other member of a confounded pair
            ax.plot([i], [a.model.rms * factor], "D", mfc="none", color="C1", ms=7,
                    label=f"or + {a.added} (confounded)")
            ax.annotate(f"or {a.added}", (i, a.model.rms * factor), fontsize=7, xytext=(6, 4),
                        textcoords="offset points")
    ax.axhline(diagnosis.noise_rms * factor, color="C3", ls="--", label="noise")
    ax.set_xticks(x, ["base"] + [f"+ {r.added}" for r in rungs[1:]], fontsize=8)
    ax.set_ylabel(f"rms [{unit}]")
    ax.set_title("error ladder")
    ax.legend(fontsize=7)
    return fig


def intervals_figure(model):
    """Each global parameter of ``model`` with its 95 % interval (one small panel each)."""
    est = model.global_estimates()
    if not est:
        return None
    fig = _figure(2.2 * len(est) + 0.5, 2.4)
    axes = np.atleast_1d(fig.subplots(1, len(est)))
    for ax, (name, e) in zip(axes, est.items()):
        lo, hi = e.ci95
        ok = math.isfinite(lo) and math.isfinite(hi)
        ax.errorbar([0], [e.value], yerr=[[e.value - lo], [hi - e.value]] if ok else None, fmt="o", capsize=4)
        ax.set_xticks([])
        ax.set_title(f"{name} [{e.unit}]" if e.unit else name, fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"parameters of {model.label} (95 % intervals)", fontsize=9)
    return fig


def profile_figure(ranking):
    profs = [(r.id, p) for r in ranking.rows for p in r.profiles.values()]
    if not profs:
        return None
    from .ranking import PROFILE_LIMIT
    fig = _figure(3.0 * len(profs) + 0.5, 2.6)
    axes = np.atleast_1d(fig.subplots(1, len(profs)))
    for ax, (eid, p) in zip(axes, profs):
        ax.plot(p.values, p.delta, "o-", ms=3)
        ax.axhline(PROFILE_LIMIT, color="C3", ls="--", lw=0.8)
        ax.set_xlabel(f"{p.name} ({eid})", fontsize=8)
        ax.set_ylabel("2 Δ log-likelihood", fontsize=8)
        ax.set_title("flat" if p.flat else "curved", fontsize=8)
        ax.tick_params(labelsize=7)
    return fig


def separation_figure(experiment, ranking, pair):
    """A confounded pair: left, the data (residuals of the current model) against the shared signature
    feature with each alternative's change of the model; right, the two fitted alternatives
    extrapolated where they part (the pair's separating measurement), the data's range shaded."""
    current = ranking.current
    a, b = pair.rows if pair.rows else (None, None)
    if a is None:
        return None
    feats = experiment.features(current.values, list(current.effect_objects))
    # the data along their order (time, arc length) when there is one: a signature feature such as speed
    # may pass the same values twice
    feature = experiment.order_feature if experiment.order_feature in feats else (
        a.effect.signature or b.effect.signature)
    sep = pair.separation
    panels = 1 + bool(sep and sep.get("curves"))
    if feature not in feats and panels == 1:
        return None
    fig = _figure(4.6 * panels + 0.5, 3.4)
    axes = np.atleast_1d(fig.subplots(1, panels))
    factor, unit = display_scale(experiment.unit, current.residuals)
    units = getattr(experiment, "FEATURE_UNITS", {})
    ax = axes[0]
    if feature in feats:
        m = current.mask
        x = np.asarray(feats[feature], dtype=float)[m]
        order = np.argsort(x)
        ax.plot(x, current.residuals[m] * factor, "k.", ms=4, label=f"data - {current.label}")
        for k, row in enumerate((a, b)):
            change = (current.residuals - row.model.residuals)[m] * factor
            ax.plot(x[order], change[order], "-" if k == 0 else "--", color=f"C{k}", lw=1.4, label=f"+ {row.id}")
        sigma = ranking.sigma
        if sigma:
            ax.axhspan(-2 * sigma * factor, 2 * sigma * factor, color="0.92", zorder=0)
        ax.set_xlabel(f"{feature} [{units[feature]}]" if units.get(feature) else feature, fontsize=8)
        ax.set_ylabel(f"residual / model change [{unit}]", fontsize=8)
        ax.set_title("in the data: alike", fontsize=9)
        ax.legend(fontsize=7)
        ax.tick_params(labelsize=7)
    if panels == 2:
        ax = axes[-1]
        c = sep["curves"]
        if "gap" in c:       # the difference of the two, against what a measurement needs
            ax.semilogy(c["x"], np.maximum(c["gap"], 1e-300), "-", color="C0", lw=1.4, label=c["gap_label"])
            ax.semilogy(c["x"], c["needed"], "--", color="C3", lw=1.0, label=c["needed_label"])
            ax.set_ylim(bottom=max(1e-3 * float(np.max(c["needed"])), float(np.min(c["needed"])) * 1e-2))
        else:
            ax.plot(c["x"], c["a"], "-", color="C0", lw=1.4, label=a.id)
            ax.plot(c["x"], c["b"], "--", color="C1", lw=1.4, label=b.id)
        lo, hi = sep["data_range"]
        ax.axvspan(lo, hi, color="0.9", zorder=0, label="measured range")
        if sep.get("at") is not None:
            ax.axvline(sep["at"], color="C3", lw=0.8, ls=":", label=f"{sep.get('level', 3):g} sigma apart")
        ax.set_xlabel(c["xlabel"], fontsize=8)
        ax.set_ylabel(c.get("gap_label", c["ylabel"]) if "gap" in c else c["ylabel"], fontsize=7)
        ax.set_title(f"extrapolated: where {a.id} and {b.id} part", fontsize=9)
        ax.legend(fontsize=7)
        ax.tick_params(labelsize=7)
    return fig


def structure_figure(diagnosis, top: int = 3):
    """The residuals of the model the structure describes (the final one, or the last without suspicious
    effects) against the features that carry it (best first), with the line of the regression and its
    share of the residual variance."""
    shares = diagnosis.structure[:top]
    if not shares:
        return None
    exp, model = diagnosis.experiment, diagnosis.structure_model
    feats = exp.features(model.values, list(model.effect_objects))
    factor, unit = display_scale(exp.unit, model.residuals)
    fig = _figure(3.2 * len(shares) + 0.6, 2.8)
    axes = np.atleast_1d(fig.subplots(1, len(shares)))
    from .structure import local_differences

    m = model.mask
    order = int(getattr(exp, "local_order", 0))
    labels = np.asarray(exp.groups)[m]
    r, _ = local_differences(model.residuals[m] * factor, labels, order, centre=False)
    for ax, s in zip(axes, shares):
        x, _ = local_differences(np.asarray(feats[s.feature], dtype=float)[m], labels, order, centre=True)
        ax.plot(x, r, ".", ms=3, color="C0")
        if np.ptp(x) > 0 and x.size >= 3:
            coef = np.polyfit(x, r, 2)
            grid = np.linspace(x.min(), x.max(), 50)
            ax.plot(grid, np.polyval(coef, grid), "C3-", lw=1.2)
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_xlabel(f"{s.feature} [{s.unit}]" if s.unit else s.feature, fontsize=8)
        what = "residual" if not order else f"residual, {order}. difference"
        ax.set_ylabel(f"{what} [{unit}]", fontsize=8)
        ax.set_title(f"{100 * s.share:.0f} % of the residual variance", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"where the error of {model.label} lies", fontsize=9)
    return fig
