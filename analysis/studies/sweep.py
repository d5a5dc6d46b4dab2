"""A parameter sweep from spec to table: design, run, results, Sobol indices, plots.

``run_sweep(load_spec("SPEC.toml"))`` draws the spec's design, runs every
point with :func:`analysis.studies.executor.run_points` (resuming a stopped
sweep from its output folder), writes ``results.csv`` / ``results.parquet``
with every input and output, ``sensitivity.csv`` for saltelli designs, and
the PNG plots of the spec (or the model's default plots) under ``plots/``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Callable, Sequence

from . import plots as plotting
from .design import design_points
from .executor import RunResult, run_points
from .sensitivity import SobolIndices, indices_for
from .spec import SweepSpec
from .store import results_columns, write_csv, write_results

DEFAULT_ROOT = Path("skisnow-output") / "sweep"


@dataclass
class SweepResult:
    folder: Path
    run: RunResult
    columns: dict[str, list]
    tables: tuple[Path, ...]
    plots: list[Path] = field(default_factory=list)
    sensitivity: list[SobolIndices] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def model_point(evaluate: Callable[[dict], dict], outputs: Sequence[str], point: dict) -> dict:
    """Run the model at ``point`` and insist on the outputs the sweep asked for."""
    result = evaluate(point)
    if isinstance(result, dict) and result.get("converged") is not False:
        missing = [name for name in outputs if name not in result]
        if missing:
            raise KeyError(f"the model returned no {missing}")
    return result


def output_folder(spec: SweepSpec, out: str | Path | None = None) -> Path:
    """``out`` if given, else the spec's ``out``, else skisnow-output/sweep/<spec name>."""
    if out is not None:
        return Path(out)
    if spec.out is not None:
        return spec.out
    return DEFAULT_ROOT / (spec.path.stem if spec.path else spec.model.name)


def run_sweep(spec: SweepSpec, *, out: str | Path | None = None, scheduler=None, workers: int | None = None,
              progress: bool = True, draw_plots: bool = True, retry_failed: bool = False,
              on_record: Callable | None = None) -> SweepResult:
    """Run (or resume) the sweep of ``spec``; see the module docstring."""
    model = spec.model
    folder = output_folder(spec, out)
    points = design_points(spec)
    function = partial(model_point, model.evaluate, tuple(spec.outputs))
    manifest = {"model": model.name, "model_version": model.version, "design": spec.design,
                "samples": spec.samples, "seed": spec.seed, "spec": spec.text,
                "spec_path": str(spec.path) if spec.path else None}
    run = run_points(function, points, folder=folder, scheduler=scheduler, workers=workers,
                     batch_size=spec.batch_size, progress=progress, label=f"sweep {model.name}",
                     identity=f"{model.name}@{model.version}:{model.function_name}",
                     manifest=manifest, retry_failed=retry_failed, on_record=on_record)

    columns = results_columns(points, run.records, model.parameter_names, spec.outputs)
    units = {p.name: p.unit for p in model.parameters}
    units.update({o.name: o.unit for o in model.outputs})
    types = {p.name: ("str" if p.kind == "choice" else p.kind) for p in model.parameters}
    types.update({o.name: o.kind for o in model.outputs})
    tables = write_results(folder, columns, units=units, types=types,
                           metadata={"model": model.name, "design": spec.design, "seed": spec.seed})
    result = SweepResult(folder=folder, run=run, columns=columns, tables=tables)

    if spec.design == "saltelli":
        result.sensitivity, problems = indices_for(spec, columns)
        same: dict[str, list[str]] = {}  # outputs failing for the same reason share one note
        for name, text in problems.items():
            same.setdefault(text.removeprefix(f"{name}: "), []).append(name)
        result.notes += [f"no Sobol indices of {', '.join(names)}: {text}" for text, names in same.items()]
        if result.sensitivity:
            rows = [row for indices in result.sensitivity for row in indices.rows()]
            sens = {key: [row[key] for row in rows] for key in rows[0]}
            result.tables += (write_csv(folder / "sensitivity.csv", sens),)

    if draw_plots:
        result.plots, skipped = draw_sweep_plots(spec, columns, result.sensitivity, folder / "plots", units)
        result.notes += skipped
    return result


def draw_sweep_plots(spec: SweepSpec, columns: dict[str, list], sensitivity: Sequence[SobolIndices],
                     folder: Path, units: dict[str, str]) -> tuple[list[Path], list[str]]:
    """The spec's plots (or the model's defaults), plus one Sobol plot per output with indices."""
    descs: list[dict[str, Any]] = [dict(p) for p in (spec.plots or spec.model.plots)]
    by_output = {s.output: s for s in sensitivity}
    listed = {d.get("output") for d in descs if d.get("kind") == "sobol"}
    descs += [{"kind": "sobol", "output": name} for name in by_output if name not in listed]
    drawn, skipped = [], []
    for desc in descs:
        problem = plotting.check_plot(desc, list(columns), spec.model.references)
        if problem:  # a default plot of the model over an output this sweep did not keep
            skipped.append(f"a {desc.get('kind')} plot skipped: {problem}")
            continue
        if desc["kind"] == "sobol" and desc["output"] not in by_output:
            skipped.append(f"plot {plotting.plot_name(desc)} skipped: no Sobol indices of {desc['output']}")
            continue
        drawn.append(plotting.draw(desc, columns, folder, references=spec.model.references,
                                   sensitivity=by_output, units=units))
    return drawn, skipped
