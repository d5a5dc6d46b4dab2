"""A single-file HTML report of a diagnosis, its PNG plots embedded (base64)."""
from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from . import plots
from .tables import (ESTIMATES_HEADER, LADDER_HEADER, RANKING_HEADER, estimates_rows, html_table, ladder_rows,
                     ranking_rows)

CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
td, th { border: 1px solid #ccc; padding: 2px 6px; text-align: left; }
th { background: #f0f0f0; } .verdict { font-size: 1.1em; padding: 0.6em; background: #eef5ff; }
img { max-width: 100%; } li { font-size: 0.9em; } .small { font-size: 0.8em; color: #555; }
"""


MARKER = "skisnow diagnose"   # written into every JSON and HTML file of ours


def figure_html(fig, alt: str) -> str:
    """``fig`` as an embedded PNG image (empty when there is no figure)."""
    if fig is None:
        return ""
    data = base64.b64encode(plots.png_bytes(fig)).decode("ascii")
    return f'<p><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}"></p>'


def _list(items) -> str:
    items = [i for i in items if i]
    return "<ul>" + "".join(f"<li>{html.escape(str(i))}</li>" for i in items) + "</ul>" if items else ""


def _whiteness_rows(model) -> list[list[str]]:
    w = model.whiteness
    rows = [[name, f"{t['statistic']:.3g}", f"{t['p_value']:.3g}", t.get("what", "")] for name, t in w.tests.items()]
    rows.append(["noise model", f"sigma {w.noise.sigma:.4g}", f"rho {w.noise.rho:.2f}",
                 "AR(1) within each series, " + ("sigma known" if w.noise.sigma_known else "sigma estimated")])
    return rows


def render(diagnosis) -> str:
    exp = diagnosis.experiment
    sigma = diagnosis.noise_rms
    parts = [f'<!DOCTYPE html><html><head><meta charset="utf-8"><meta name="generator" content="{MARKER}">',
             f"<title>diagnosis: {html.escape(exp.describe())}</title><style>{CSS}</style></head><body>",
             f"<h1>Diagnosis of {html.escape(exp.describe())}</h1>",
             f'<p class="verdict"><b>Verdict:</b> {html.escape(diagnosis.verdict_text())}</p>',
             f"<p>Measured: {html.escape(exp.measured)} [{html.escape(exp.unit)}]; noise sigma = {sigma:.4g} "
             f"{html.escape(exp.unit)} ({'known' if diagnosis.noise_known else 'estimated'}); "
             f"{diagnosis.base.residuals.size} residual components; "
             f"{len(diagnosis.outliers)} outlier(s) left out; {diagnosis.seconds:.1f} s.</p>"]
    limits = getattr(diagnosis, "detection_limits", [])
    if limits:
        parts.append("<p>Effects not in the model, with the smallest strength these data would detect "
                     "(found about half the time at the limit, nearly always at twice it):</p>"
                     + _list([d.text() for d in limits]))

    parts.append("<h2>Measured and model, before and after</h2>")
    parts.append(figure_html(plots.data_figure(diagnosis), "data and models"))
    parts.append("<h2>Where the model fails: residuals against the signature features</h2>")
    parts.append(figure_html(plots.residual_figure(diagnosis), "residuals"))
    parts.append("<h3>Is it noise?</h3>")
    parts.append("<p>base model</p>" + html_table(["test", "statistic", "p-value", "what"], _whiteness_rows(diagnosis.base)))
    if diagnosis.final is not diagnosis.base:
        parts.append(f"<p>{html.escape(diagnosis.final.label)}</p>"
                     + html_table(["test", "statistic", "p-value", "what"], _whiteness_rows(diagnosis.final)))

    for i, ranking in enumerate(diagnosis.rankings):
        parts.append(f"<h2>Ranking of the effects against {html.escape(ranking.current.label)}</h2>")
        parts.append(html_table(RANKING_HEADER, ranking_rows(ranking, sigma), "ranking"))
        parts.append(f'<p class="small">significant: p &lt; {ranking.threshold:.2g} (alpha / number of effects) '
                     "and ΔAIC &lt; 0.  p-values: " + html.escape(", ".join(sorted({r.p_method for r in ranking.rows}))) + "</p>")
        parts.append(figure_html(plots.ranking_figure(ranking), "ranking"))
        parts.append(figure_html(plots.profile_figure(ranking), "profiles"))
        notes = []
        for r in ranking.rows:
            notes += [f"{r.id}: confounded: {n}" for n in r.confounded]
            notes += [f"{r.id}: {n}" for n in r.notes + r.model.notes]
        notes += [f"confounded pair {p.effects[0]} / {p.effects[1]} (cosine {p.cosine:.2f}): {p.measurement}"
                  + (f" ({p.suggestion})" if p.separation else "") for p in ranking.pairs]
        notes += [f"skipped {s.effect} ({s.kind}): {s.reason}" for s in ranking.skipped]
        parts.append(_list(notes))
        for pair in ranking.pairs:
            parts.append(f"<h3>Where {html.escape(pair.effects[0])} and {html.escape(pair.effects[1])} part</h3>")
            parts.append(f"<p>{html.escape(pair.measurement)}</p>")
            parts.append(figure_html(plots.separation_figure(diagnosis.experiment, ranking, pair),
                                     "confounded pair: predictions against the data"))
        if i < len(diagnosis.steps):
            parts.append(f"<p><b>Decision:</b> {html.escape(diagnosis.steps[i].reason)}</p>")

    if diagnosis.suspicions:
        parts.append("<h2>Effects that look like a stand-in</h2>")
        parts.append(html_table(["effect", "check", "why"],
                                [[s.effect, s.check, s.reason] for s in diagnosis.suspicions]))
        parts.append('<p class="small">physical_range: a parameter outside its physical range or pushed to the '
                     "end of its fitted range; leave_one_out: the stack does not predict a series left out "
                     "(docs/diagnosis.md). The effects stay in the model; the verdict is unexplained.</p>")
    if diagnosis.structure:
        parts.append("<h2>Where the remaining error lies</h2>")
        parts.append(f"<p>{html.escape(diagnosis.structure_text().lstrip('; '))}</p>")
        parts.append(html_table(["feature", "share of the residual variance", "trend"],
                                [[s.feature, f"{100 * s.share:.0f} %", s.trend] for s in diagnosis.structure[:5]]))
        parts.append('<p class="small">the final residuals regressed on one feature at a time (a line with an '
                     "intercept per series); features that rise together share the structure.</p>")
        parts.append(figure_html(plots.structure_figure(diagnosis), "remaining error against the features"))
    parts.append("<h2>Error ladder</h2>")
    parts.append(html_table(LADDER_HEADER, ladder_rows(diagnosis.rungs, sigma), "ladder"))
    parts.append(figure_html(plots.ladder_figure(diagnosis), "error ladder"))
    parts.append(f"<h2>Parameters of {html.escape(diagnosis.final.label)}</h2>")
    parts.append(html_table(ESTIMATES_HEADER, estimates_rows(diagnosis.final)))
    parts.append(figure_html(plots.intervals_figure(diagnosis.final), "parameter intervals"))
    parts.append('<p class="small">intervals: sandwich covariance under the fitted AR(1) noise model '
                 "(s^2 (J'J)^-1 for white noise); parameters local to one series (e.g. a run's pose) are not listed.</p>")
    explanations = [f"{e.id}: {e.explanation}" for e in diagnosis.candidates if e.explanation]
    if explanations:
        parts.append("<h2>The effects</h2>" + _list(explanations))
    if diagnosis.outliers:
        parts.append("<h2>Outliers left out</h2>" + _list(
            f"{o['series']}, component {o['index']}: residual {o['residual']:.4g} {exp.unit}" for o in diagnosis.outliers))
    for key, rows in diagnosis.checks.items():
        if rows:
            header = list(rows[0])
            parts.append(f"<h2>Checks ({html.escape(key)} model)</h2>"
                         + html_table(header, [[_cell(r.get(h)) for h in header] for r in rows]))
    parts.append("<h2>Options</h2><pre>" + html.escape(json.dumps(diagnosis.options, indent=1, default=str)) + "</pre>")
    parts.append("</body></html>")
    return "\n".join(p for p in parts if p)


def _cell(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def write_report(diagnosis, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render(diagnosis), encoding="utf-8")
    return path
