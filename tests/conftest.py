import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("MPLBACKEND", "Agg")

try:   # no tqdm monitor thread: it would outlive the first progress bar, and a process with threads
    import tqdm   # is not forked by the doc-example runner (tests/docs/test_examples.py)

    tqdm.tqdm.monitor_interval = 0
except ImportError:
    pass
