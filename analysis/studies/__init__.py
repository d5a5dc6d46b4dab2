"""Design studies at scale: parameter sweeps and benchmark campaigns on dask.distributed.

The engine is physics-free.  A domain registers a :class:`StudyModel` (its
parameters, outputs and a top-level ``evaluate(point) -> dict``); a
``SPEC.toml`` names the model, the design and the swept ranges; ``run_sweep``
runs it and writes the results table, Sobol indices and plots.  Any other
campaign of independent points uses :func:`run_points` directly.
"""
from .design import design_points, design_size, spawn_seeds
from .executor import ClusterMap, ExecutorError, RunResult, connect, run_points
from .models import (StudyModel, StudyOutput, StudyParameter, get_model, model_names, register_model,
                     unregister_model)
from .sensitivity import SensitivityError, SobolIndices, sobol_indices
from .spec import SpecError, SweepSpec, load_spec, parse_spec
from .store import PointRecord, RunStore, StoreError
from .sweep import SweepResult, run_sweep

__all__ = ["ClusterMap", "ExecutorError", "PointRecord", "RunResult", "RunStore", "SensitivityError", "SobolIndices",
           "SpecError", "StoreError", "StudyModel", "StudyOutput", "StudyParameter", "SweepResult",
           "SweepSpec", "connect", "design_points", "design_size", "get_model", "load_spec", "model_names",
           "parse_spec", "register_model", "run_points", "run_sweep", "sobol_indices", "spawn_seeds",
           "unregister_model"]
