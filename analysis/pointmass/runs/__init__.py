"""Experiments: the measured data of one case and how the model predicts them."""
from .base import PointMassExperiment, PointMassFit
from .path import PathRun
from .straight_run import StraightRun
from .traverse import Traverse

__all__ = ["PathRun", "PointMassExperiment", "PointMassFit", "StraightRun", "Traverse", "experiment_from_case"]


def experiment_from_case(case) -> PointMassExperiment:
    """The experiment object of a ``straight_run`` or ``traverse`` case (docs/cases.md)."""
    from ...cases import CaseError
    kinds = {"straight_run": StraightRun, "traverse": Traverse}
    if case.experiment not in kinds:
        raise CaseError(f"the friction fit handles straight_run and traverse cases, not '{case.experiment}'",
                        path=case.toml_path)
    return kinds[case.experiment].from_case(case)
