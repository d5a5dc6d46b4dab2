"""The result of a diagnosis: ladder, rankings, verdict; JSON, text, HTML.

``Diagnosis.to_json()`` is the document of docs/cases.md ("Output of
skisnow diagnose"): its keys ``experiment``, ``base``, ``ranking``,
``missing_effect``, ``final``, ``noise_rms`` and ``unexplained`` come first and
mean what the contract says; further keys (``verdict``, ``ladder``,
``skipped``, ``confounded``, ``whiteness``, ``outliers``, ``checks``, ...)
follow.  ``rms`` values are over the residual components used in the fit
(outliers that were left out are listed under ``outliers``).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..cases.json_values import json_value
from .model_fit import ModelFit
from .ranking import Ranking
from .report_html import MARKER
from .tables import ladder_html, ladder_table, ranking_html, ranking_table, text_grid



@dataclass
class Rung:
    """One step of the error ladder: the model after adding ``added`` (``how``: base, user, auto)."""

    model: ModelFit
    added: str | None
    how: str
    effects: list = field(default_factory=list)
    ranking: Ranking | None = None
    #: the other member(s) of a confounded pair, fitted in place of ``added`` (how = "alternative")
    alternatives: list["Rung"] = field(default_factory=list)

    def to_json(self) -> dict:
        m = self.model
        out = {"effects": list(m.effects), "added": self.added, "how": self.how, "rms": json_value(m.rms),
               "loo_rms": json_value(m.loo_rms), "aic": json_value(m.aic), "bic": json_value(m.bic),
               "consistent_with_noise": m.consistent, "noise_sigma": json_value(m.noise.sigma),
               "noise_rho": json_value(m.noise.rho), "parameters": m.parameters_json(), "notes": list(m.notes)}
        if self.alternatives:
            out["alternatives"] = [a.to_json() for a in self.alternatives]
        return out


class Ladder(list):
    """The rungs base -> + effect -> ..., with a table."""

    def __init__(self, rungs, sigma=None, unit=""):
        super().__init__(rungs)
        self.sigma, self.unit = sigma, unit

    @property
    def rms(self) -> list[float]:
        return [r.model.rms for r in self]

    def table(self) -> str:
        return ladder_table(self, self.sigma)

    def _repr_html_(self) -> str:
        return ladder_html(self, self.sigma)


@dataclass
class Diagnosis:
    """What :func:`~analysis.diagnosis.diagnose` found."""

    experiment: Any
    rungs: list[Rung]
    rankings: list[Ranking]
    steps: list
    verdict: str
    missing_effect: str | None
    unexplained: bool
    outliers: list[dict]
    checks: dict
    options: dict
    candidates: list
    seconds: float = 0.0
    notes: list[str] = field(default_factory=list)
    rerun: Callable[..., "Diagnosis"] | None = field(default=None, repr=False, compare=False)
    """The engine that made this diagnosis (:func:`analysis.diagnosis.diagnose`); :meth:`add` calls it again."""
    noise_check: Any = None
    """The declared noise level against its model-free estimate (:class:`.whiteness.NoiseCheck`), when declared."""
    structure: list = field(default_factory=list)
    """When unexplained: the features the residuals of :attr:`structure_model` follow, best first
    (:mod:`.structure`)."""
    structure_of: Any = None
    """The model whose residuals :attr:`structure` regresses (None: the final one)."""
    suspicions: list = field(default_factory=list)
    """Checks the final model's effects failed (:class:`.suspicion.Suspicion`): they fit, but look like a
    stand-in for something else; each sets ``unexplained``."""
    detection_limits: list = field(default_factory=list)
    """For every effect not in the final model: the smallest strength these data would detect
    (:mod:`.detection`)."""

    # -- views ---------------------------------------------------------------------------
    @property
    def base(self) -> ModelFit:
        return self.rungs[0].model

    @property
    def final(self) -> ModelFit:
        return self.rungs[-1].model

    @property
    def structure_model(self) -> ModelFit:
        """The model :attr:`structure` describes: the final one, or, when its effects look like a stand-in
        (:attr:`suspicions`), the last rung of the ladder without them (what they absorbed)."""
        return self.structure_of if self.structure_of is not None else self.final

    @property
    def ranking(self) -> Ranking:
        """The ranking against the model before the first automatic addition."""
        return self.rankings[0]

    @property
    def ladder(self) -> Ladder:
        return Ladder(self.rungs, self.noise_rms, self.experiment.unit)

    @property
    def noise_rms(self) -> float:
        """The noise standard deviation: the case's when known, else the final model's estimate."""
        return self.experiment.sigma if self.experiment.sigma is not None else self.final.noise.sigma

    @property
    def noise_known(self) -> bool:
        return self.experiment.sigma is not None

    def add(self, *effects, **options) -> "Diagnosis":
        """The diagnosis again with ``effects`` added by hand after the ones added before."""
        if self.rerun is None:
            raise RuntimeError("this diagnosis was not made by the engine: call analysis.diagnosis.diagnose yourself")
        opts = dict(self.options)
        opts.update(options)
        opts["add"] = list(opts.get("add", [])) + list(effects)
        opts["candidates"] = self.candidates if opts.get("candidates") is None else opts["candidates"]
        return self.rerun(self.experiment, **opts)

    # -- JSON ------------------------------------------------------------------------------
    def to_json(self) -> dict:
        exp = self.experiment
        doc = {
            "experiment": exp.kind,
            "base": self.base.to_json(),
            "ranking": self.ranking.to_json(),
            "missing_effect": self.missing_effect,
            "final": self.final.to_json(),
            "noise_rms": json_value(self.noise_rms),
            "unexplained": bool(self.unexplained),
            "verdict": self.verdict,
            "noise_known": self.noise_known,
            "title": exp.title,
            "case": str(exp.source) if exp.source else None,
            "measured": exp.measured,
            "unit": exp.unit,
            "ladder": [r.to_json() for r in self.rungs],
            "decisions": [s.reason for s in self.steps],
            "skipped": [s.to_json() for s in self.ranking.skipped],
            "confounded": [p.to_json() for p in self.ranking.pairs],
            "whiteness": {"base": self.base.whiteness.to_dict(), "final": self.final.whiteness.to_dict()},
            "outliers": list(self.outliers),
            "checks": self.checks,
            "options": {k: v for k, v in self.options.items()},
            "seconds": self.seconds,
            "notes": list(self.notes),
            "noise_check": self.noise_check.to_dict() if self.noise_check is not None else None,
            "structure": [s.to_dict() for s in self.structure[:5]],
            "structure_model": self.structure_model.label if self.structure else None,
            "suspicious": [s.to_dict() for s in self.suspicions],
            "detection_limits": {d.effect: d.to_dict() for d in self.detection_limits},
            "generator": MARKER,
        }
        return json_value(doc, fallback=str)

    def write_json(self, path, *, overwrite: bool = False) -> Path:
        path = Path(path)
        refuse_foreign(path, overwrite)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=2) + "\n", encoding="utf-8")
        return path

    def report(self, path, *, overwrite: bool = False) -> Path:
        """Write the single-file HTML report (plots embedded) to ``path``."""
        from .report_html import write_report

        path = Path(path)
        refuse_foreign(path, overwrite)
        return write_report(self, path)

    # -- text ------------------------------------------------------------------------------
    def verdict_text(self) -> str:
        unit = self.experiment.unit
        if self.verdict == "noise_misdeclared":
            c = self.noise_check
            return (f"noise misdeclared: the residuals are consistent with noise, but {c.ratio:.2g} x the declared "
                    f"noise ({c.declared:.4g} {unit}): the noise level is probably misdeclared; estimated sigma = "
                    f"{self.noise_rms:.4g} {unit} (without a model, from second differences: {c.robust:.4g} {unit}); "
                    f"no effect is needed (base rms {self.base.rms:.4g} {unit})")
        if self.verdict == "none":
            return (f"none: the base model explains the data (rms {self.base.rms:.4g} {unit}, "
                    f"noise {self.noise_rms:.4g} {unit})")
        if self.verdict == "confounded" and self.missing_effect:
            pairs = [p for p in self.ranking.pairs if self.missing_effect in p.effects]
            others = [e for p in pairs for e in p.effects if e != self.missing_effect]
            alt = [a for r in self.rungs for a in r.alternatives]
            alt_rms = "; ".join(f"with {a.added} instead: {a.model.rms:.4g} {unit}" for a in alt)
            return (f"confounded: {self.missing_effect} and {', '.join(others)} explain the data equally well; "
                    f"{self.missing_effect} (the lower AIC) is added: error {self.base.rms:.4g} -> "
                    f"{self.final.rms:.4g} {unit} (noise {self.noise_rms:.4g} {unit}"
                    + (f"; {alt_rms}" if alt_rms else "") + "). To separate them: "
                    + "; ".join(f"{p.measurement} ({p.suggestion})" if p.separation else p.suggestion
                                for p in pairs))
        if self.verdict == "confounded":
            row = self.ranking.rows[0]
            pairs = [p.suggestion for p in self.ranking.pairs if row.id in p.effects]
            hint = pairs[0] if pairs else row.effect.distinguish
            return (f"confounded: {row.id} helps but is not pinned down: " + "; ".join(row.confounded)
                    + (f". To separate: {hint}" if hint else ""))
        if self.verdict == "unexplained" and self.suspicions and self.final.consistent:
            which = f"the model with {', '.join(self.final.effects)}" if self.final.effects else "the base model"
            return (f"unexplained: {which} fits the data (error {self.base.rms:.4g} -> "
                    f"{self.final.rms:.4g} {unit}, noise {self.noise_rms:.4g} {unit}) but looks like a stand-in for "
                    "something no library effect describes: " + "; ".join(s.reason for s in self.suspicions)
                    + self.structure_text())
        if self.verdict == "unexplained":
            extra = f" after adding {', '.join(self.final.effects)}" if self.final.effects else ""
            failed = ", ".join(self.final.whiteness.failed()) or "tests"
            return (f"unexplained: structure remains in the residuals{extra} that no library effect removes "
                    f"(rms {self.final.rms:.4g} {unit}, noise {self.noise_rms:.4g} {unit}; failed: {failed})"
                    + self.structure_text()
                    + "".join(f"; suspicious: {s.reason}" for s in self.suspicions))
        choice = self.final.choices.get(self.verdict)
        named = f"{self.verdict} ({choice})" if choice else self.verdict
        if not self.final.consistent:     # a restriction, judged on the model it restricted
            return (f"missing effect: {named}; error {self.base.rms:.4g} -> {self.final.rms:.4g} {unit} "
                    f"(noise {self.noise_rms:.4g} {unit}) with far fewer parameters; " + "; ".join(self.notes))
        return (f"missing effect: {named}; error {self.base.rms:.4g} -> {self.final.rms:.4g} {unit} "
                f"(noise {self.noise_rms:.4g} {unit}); the residuals are now consistent with noise")

    def structure_text(self) -> str:
        """"; the remaining error grows with speed^2 (64 % of it), ...: ..." (empty without structure)."""
        from .structure import structure_text

        if not self.structure:
            return ""
        text = "; " + structure_text(self.structure, unit=self.experiment.unit)
        if self.structure_model is not self.final:
            text = text.replace("the remaining error", f"without them, the error (of the model {self.structure_model.label})", 1)
        top = self.structure[0].feature
        same = [e.id for e in self.candidates if e.signature == top]
        if same:
            text += (f": the library's effects of {top} ({', '.join(same)}) do not remove it, a term of another "
                     f"shape in {top} is missing")
        else:
            text += f": no library effect acts through {top}"
        return text

    def summary(self) -> str:
        exp, base = self.experiment, self.base
        sigma = self.noise_rms
        groups = len(set(exp.groups.tolist())) if hasattr(exp.groups, "tolist") else "?"
        lines = [f"{exp.describe()}: {exp.measured} [{exp.unit}]",
                 f"noise: sigma = {sigma:.4g} {exp.unit} ({'known' if self.noise_known else 'estimated'}); "
                 f"{base.residuals.size} residual components in {groups} {exp.series_name}(s)"
                 + (f"; {len(self.outliers)} outlier(s) left out" if self.outliers else "")]
        w = base.whiteness
        tests = ", ".join(f"{k} p={v['p_value']:.2g}" for k, v in w.tests.items())
        lines.append(f"base model: rms {base.rms:.4g} {exp.unit} ({base.rms / sigma:.2f} x noise); "
                     f"{'consistent with noise' if w.consistent else 'NOT consistent with noise'} ({tests})")
        for rung, ranking in zip([r for r in self.rungs if r.ranking is not None], self.rankings):
            lines.append("")
            lines.append(f"ranking against {ranking.current.label}:")
            lines.append(ranking_table(ranking, sigma))
        lines.append("")
        lines.append("decisions:")
        lines += [f"  {s.reason}" for s in self.steps]
        lines.append("")
        lines.append("error ladder:")
        lines.append(self.ladder.table())
        for key, rows in self.checks.items():
            if rows:
                header = list(rows[0])
                lines.append(f"checks of the {key} model (measured, not fitted):")
                lines.append("  " + text_grid(header, [[_fmt(r.get(h)) for h in header] for r in rows]).replace("\n", "\n  "))
        if self.notes:
            lines.append("")
            lines += [f"note: {n}" for n in self.notes]
        lines.append("")
        lines.append(f"verdict: {self.verdict_text()}")
        if self.detection_limits:
            lines.append("effects not in the model (the smallest strength these data would detect):")
            lines += [f"  {d.text()}" for d in self.detection_limits]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def _repr_html_(self) -> str:
        import html as h

        sigma = self.noise_rms
        from .plots import ladder_figure
        from .report_html import figure_html

        parts = [f"<h3>{h.escape(self.experiment.describe())}</h3>",
                 f"<p><b>verdict:</b> {h.escape(self.verdict_text())}</p>",
                 f"<p>ranking against {h.escape(self.ranking.current.label)}</p>",
                 ranking_html(self.ranking, sigma), "<p>error ladder</p>", ladder_html(self.rungs, sigma),
                 figure_html(ladder_figure(self), "error ladder")]
        return "\n".join(parts)


def _fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def refuse_foreign(path: Path, overwrite: bool) -> None:
    """Refuse to replace a file that skisnow diagnose did not write, unless ``overwrite``."""
    if overwrite or not path.exists():
        return
    if path.is_dir():
        raise IsADirectoryError(f"{path} is a folder, not a file")
    try:
        head = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        head = ""
    if MARKER not in head:
        raise FileExistsError(f"{path} exists and was not written by skisnow diagnose; "
                              "choose another name or pass --overwrite")
