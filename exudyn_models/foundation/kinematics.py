"""Where the running surface is: a constant affine map from the beam coordinates.

For both ANCF elements the reference line r0, the lateral director ry and the
normal director rz at a material point are linear in the element's absolute
nodal coordinates (positions and slopes):

    u = (r0, ry, rz) = B q_e + b        (9 values; B is 9 x m_e, b constant).

ObjectANCFBeam interpolates positions and both cross-section slopes linearly
between its two nodes; ObjectANCFCable2D interpolates position and slope with
cubic Hermite functions, ry is the constant (0, 1, 0) and rz the tangent turned
by 90 degrees, (-t_z, 0, t_x).  The foundation only sees these maps.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PointMaps:
    """Affine maps for n material points: u_g = B[g] @ q[idx[g]] + b[g]."""

    x: np.ndarray        # (n,) reference position along the ski [m]
    weight: np.ndarray   # (n,) integration weight along the ski [m] (0 for output-only points)
    idx: np.ndarray      # (n, m_e) global coordinate indices of the point's element
    B: np.ndarray        # (n, 9, m_e)
    b: np.ndarray        # (n, 9)

    def __len__(self) -> int:
        return self.x.size

    def evaluate(self, q_abs: np.ndarray) -> np.ndarray:
        """(n, 9) array of (r0, ry, rz) for absolute coordinates ``q_abs``."""
        return np.einsum("gij,gj->gi", self.B, q_abs[self.idx]) + self.b

    def generalized(self, loads: np.ndarray, n_coordinates: int) -> np.ndarray:
        """Generalized force of point loads conjugate to u: ``loads`` (n, 9) -> (n_coordinates,)."""
        Q = np.zeros(n_coordinates)
        np.add.at(Q, self.idx, np.einsum("gij,gi->gj", self.B, loads))
        return Q

    def generalized_loads(self, loads: np.ndarray, n_coordinates: int) -> np.ndarray:
        """sum_g W_g B_g[:k]^T loads_g for per-length loads (n, k) on the first k of u (k = 3 or 6)."""
        k = loads.shape[1]
        contrib = np.einsum("gij,gi->gj", self.B[:, 0:k, :], loads * self.weight[:, None])
        return np.bincount(self.idx.ravel(), weights=contrib.ravel(), minlength=n_coordinates)

    def triplets(self, A: np.ndarray, columns: int = 9) -> np.ndarray:
        """sum_g W_g B_g[:k]^T A_g B_g[:columns] as sparse triplets (row, col, value); A is (n, k, columns)."""
        k = A.shape[1]
        K = np.einsum("gai,gab,gbj->gij", self.B[:, 0:k, :], A * self.weight[:, None, None], self.B[:, 0:columns, :])
        m = self.idx.shape[1]
        rows = np.repeat(self.idx[:, :, None], m, axis=2).ravel()
        cols = np.repeat(self.idx[:, None, :], m, axis=1).ravel()
        return np.column_stack([rows, cols, K.ravel()]).astype(float)
