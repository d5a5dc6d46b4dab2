"""Run every benchmark (benchmarks/bench_*.py) one after the other: python benchmarks/run_all.py"""
import os
import runpy
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

if __name__ == "__main__":
    here = Path(__file__).parent
    sys.path[:0] = [str(here), str(here.parent)]
    selected = sys.argv[1:]
    for path in sorted(here.glob("bench_*.py")):
        if selected and path.stem.removeprefix("bench_") not in selected:
            continue
        print(f"\n===== {path.name} =====", flush=True)
        runpy.run_path(str(path), run_name="__main__")
