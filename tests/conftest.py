import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("MPLBACKEND", "Agg")

# glibc: freed memory stays with the process (mmap threshold 256 MB, trim threshold 512 MB) instead
# of large freed blocks going back to the system and being faulted in again.  Alternating runs of
# tests/analysis/dlt and tests/analysis/track: 0.6-7 % less user CPU, half the system CPU.  The
# processes the tests start read the same from the environment.
_MALLOC = {"MALLOC_MMAP_THRESHOLD_": 256 * 1024 * 1024, "MALLOC_TRIM_THRESHOLD_": 512 * 1024 * 1024}
try:
    import ctypes

    _mallopt = ctypes.CDLL("libc.so.6").mallopt
    if _mallopt(-3, _MALLOC["MALLOC_MMAP_THRESHOLD_"]) == 1 and _mallopt(-1, _MALLOC["MALLOC_TRIM_THRESHOLD_"]) == 1:
        for _name, _value in _MALLOC.items():
            os.environ.setdefault(_name, str(_value))
except (OSError, AttributeError):   # not glibc: the allocator is left as it is
    pass

try:   # no tqdm monitor thread: it would outlive the first progress bar, and a process with threads
    import tqdm   # is not forked by the doc-example runner (tests/docs/test_examples.py)

    tqdm.tqdm.monitor_interval = 0
except ImportError:
    pass
