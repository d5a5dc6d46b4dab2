"""``skisnow diagnose CASE_DIR``: where does the model fail, which effect is missing (docs/diagnosis.md)."""
from __future__ import annotations

import sys
import time

from . import add_parents_argument


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "diagnose", help="fit the base model to a measurement case, rank the missing effects, add, refit",
        description="Fit the base model of the case in CASE_DIR (docs/cases.md), show where it fails, rank "
                    "every library effect of the case's kind, add the one the data support, refit, and print "
                    "the error ladder.  --json writes the JSON of docs/cases.md, --report a single-file HTML report.")
    p.add_argument("case", metavar="CASE_DIR", help="folder with case.toml and its CSV files")
    p.add_argument("--no-unit-checks", action="store_true",
                   help="read values outside the physical ranges of docs/cases.md (Plausibility) without refusing them")
    p.add_argument("--add", metavar="EFFECT", nargs="+", default=[], action="extend",
                   help="effect id(s) to add to the model first, in order")
    p.add_argument("--json", metavar="OUT.json", help="write the diagnosis as JSON (docs/cases.md)")
    p.add_argument("--report", metavar="OUT.html", help="write the HTML report (plots embedded)")
    p.add_argument("--no-auto", action="store_true", help="rank the effects but add none automatically")
    p.add_argument("--p-value", choices=("mixture", "bootstrap"), default="mixture",
                   help="likelihood-ratio p-values from the chi-bar-squared mixture (default) or a "
                        "parametric bootstrap")
    p.add_argument("--bootstrap", type=int, default=199, metavar="N", help="bootstrap draws (default 199)")
    p.add_argument("--alpha", type=float, default=0.01, help="significance level over all effects (default 0.01)")
    p.add_argument("--white-noise", action="store_true", help="assume white noise (no AR(1) correlation)")
    p.add_argument("--keep-outliers", action="store_true", help="do not leave isolated gross errors out")
    p.add_argument("--feature-trend", action="store_true",
                   help="also test the final residuals for a trend in each of the experiment's features "
                        "(docs/diagnosis.md, the feature_trend check): a trend makes the verdict unexplained")
    p.add_argument("--overwrite", action="store_true", help="replace output files skisnow did not write")
    add_parents_argument(p)
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    p.set_defaults(func=run)


def progress_printer(quiet: bool):
    t0 = time.perf_counter()

    def say(message: str) -> None:
        if not quiet:
            print(f"[{time.perf_counter() - t0:6.1f} s] {message}", file=sys.stderr, flush=True)
    return say


def warn_plugins(kind: str | None = None) -> None:
    """Warn about the entry-point modules (of experiment ``kind``, else all) that failed to import."""
    from analysis.diagnosis import plugin_errors
    for name, problem in plugin_errors(kind).items():
        print(f"skisnow: warning: the '{name}' experiments are not available: {problem}", file=sys.stderr)


def _check_outputs(args) -> None:
    """The --json and --report targets, checked before the (long) diagnosis."""
    from analysis.diagnosis.result import refuse_foreign

    from ..output import check_file

    for option, path in (("--json", args.json), ("--report", args.report)):
        target = check_file(path, option, parents=args.parents)
        if target is not None:
            refuse_foreign(target, args.overwrite)


def run(args) -> int:
    from analysis.cases import load_case
    from analysis.diagnosis import diagnose, load_experiment
    from analysis.diagnosis.model_fit import ModelFitError

    if args.bootstrap < 1:
        raise ValueError(f"--bootstrap must be >= 1, got {args.bootstrap}")
    if not 0 < args.alpha < 1:
        raise ValueError(f"--alpha must lie in (0, 1), got {args.alpha}")
    _check_outputs(args)
    case = load_case(args.case, check_units=not args.no_unit_checks)
    warn_plugins(case.experiment)
    for w in case.warnings:
        print(f"skisnow: warning: {w}", file=sys.stderr)
    experiment = load_experiment(case)
    try:
        d = diagnose(experiment, add=args.add, auto=not args.no_auto, alpha=args.alpha, p_value=args.p_value,
                     bootstrap=args.bootstrap, correlated_noise=not args.white_noise,
                     outliers=not args.keep_outliers, feature_trend=args.feature_trend,
                     progress=progress_printer(args.quiet))
    except ModelFitError as exc:      # the base model (or an effect asked for) could not be fitted
        print(f"skisnow: error: {exc}", file=sys.stderr)
        return 1
    print(d.summary())
    if args.json:
        print(f"wrote {d.write_json(args.json, overwrite=args.overwrite)}")
    if args.report:
        print(f"wrote {d.report(args.report, overwrite=args.overwrite)}")
    return 0
