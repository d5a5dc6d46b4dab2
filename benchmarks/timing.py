"""Timing helper shared by the benchmarks."""
import time


def best_of(fn, repeat: int = 3) -> float:
    """Shortest wall time [s] of ``repeat`` calls of ``fn()``."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)
