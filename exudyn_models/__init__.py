"""skisnow's Exudyn models: the ski, the snow, the foundation, assembly and solvers."""
import os as _os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")
