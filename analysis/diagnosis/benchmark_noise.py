"""The kinds of noise of the diagnosis benchmark's studies (docs/diagnosis.md, the "noise kind" column).

- ``white``: Gaussian, the sigma that case.toml declares;
- ``ar``: AR(1) along each series, rho = :data:`AR_RHO`, marginal sigma as declared;
- ``outliers``: white plus :data:`OUTLIERS` points :data:`OUTLIER_SIGMAS` sigma off (not at a series' ends);
- ``misdeclared``: white noise of :data:`MISDECLARED` x the sigma that case.toml declares.

numpy only: the independent generators use it without importing any model code.
"""
from __future__ import annotations

import math

import numpy as np

NOISE_KINDS = ("white", "ar", "outliers", "misdeclared")
AR_RHO = 0.6
OUTLIERS = 3
OUTLIER_SIGMAS = 10.0
MISDECLARED = 2.0


def check_noise_kind(kind: str) -> str:
    if kind not in NOISE_KINDS:
        raise ValueError(f"unknown noise kind '{kind}'; known: {NOISE_KINDS}")
    return kind


def true_sigma(kind: str, declared: float) -> float:
    """The standard deviation of the noise drawn for ``kind`` when case.toml declares ``declared``."""
    return declared * (MISDECLARED if check_noise_kind(kind) == "misdeclared" else 1.0)


def series_noise(kind: str, n: int, sigma: float, rng: np.random.Generator) -> tuple[np.ndarray, list[int]]:
    """(noise, outlier indices) of one noise kind on a series of n values; ``sigma`` is the declared one."""
    e = rng.standard_normal(n)
    if check_noise_kind(kind) == "ar":
        x = np.empty(n)
        x[0] = e[0]
        for i in range(1, n):
            x[i] = AR_RHO * x[i - 1] + math.sqrt(1.0 - AR_RHO ** 2) * e[i]
        e = x
    out = true_sigma(kind, sigma) * e
    chosen: list[int] = []
    if kind == "outliers":
        chosen = sorted(rng.choice(np.arange(2, n - 2), size=OUTLIERS, replace=False).tolist())
        for i in chosen:
            out[i] += OUTLIER_SIGMAS * sigma * rng.choice([-1.0, 1.0])
    return out, chosen
