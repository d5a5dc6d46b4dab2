"""Finite-volume torsion solvers on a rectangle, written apart from the series in
``exudyn_models/ski/cross_section.py`` to check it (test reference only).

Cell-centred finite volumes on a tensor grid whose lines contain every material
interface; Dirichlet 0 on the outer boundary at half a cell from the centres.

* ``poisson_seed_gj``: Delta Phi = 1, then the seed's GJ = 2 int G (y Phi_y + (z - z0) Phi_z) dA
  with gradients by differences between neighbouring cells.
* ``composite_gj``: the exact composite Saint-Venant problem div(G^-1 grad Psi) = -2,
  Psi = 0 on the boundary, GJ = 2 int Psi dA (unit twist rate).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve


def graded(breaks, cells_per_segment, grading=1.0):
    """Cell faces with ``cells_per_segment`` cells between successive ``breaks``; with
    grading > 1 the cells of each segment shrink towards its ends (cosine map)."""
    faces = [breaks[0]]
    for a, b, n in zip(breaks[:-1], breaks[1:], cells_per_segment):
        u = np.linspace(0.0, 1.0, n + 1)[1:]
        if grading > 1.0:
            u = 0.5 - 0.5 * np.cos(np.pi * u)
        faces.extend(a + (b - a) * u)
    return np.asarray(faces)


def _operator(fy, fz, coef):
    """Matrix of -div(coef grad .) with zero Dirichlet walls; coef per cell (ny, nz)."""
    ny, nz = fy.size - 1, fz.size - 1
    hy, hz = np.diff(fy), np.diff(fz)
    idx = np.arange(ny * nz).reshape(ny, nz)
    rows, cols, vals = [], [], []
    diag = np.zeros((ny, nz))
    # faces normal to y between cells (i, j) and (i+1, j)
    t = hz[None, :] / (0.5 * hy[:-1, None] / coef[:-1] + 0.5 * hy[1:, None] / coef[1:])
    for a, b in ((idx[:-1], idx[1:]), (idx[1:], idx[:-1])):
        rows.append(a.ravel()); cols.append(b.ravel()); vals.append(-t.ravel())
    diag[:-1] += t; diag[1:] += t
    t = hy[:, None] / (0.5 * hz[None, :-1] / coef[:, :-1] + 0.5 * hz[None, 1:] / coef[:, 1:])
    for a, b in ((idx[:, :-1], idx[:, 1:]), (idx[:, 1:], idx[:, :-1])):
        rows.append(a.ravel()); cols.append(b.ravel()); vals.append(-t.ravel())
    diag[:, :-1] += t; diag[:, 1:] += t
    # walls
    diag[0] += hz / (0.5 * hy[0] / coef[0]); diag[-1] += hz / (0.5 * hy[-1] / coef[-1])
    diag[:, 0] += hy / (0.5 * hz[0] / coef[:, 0]); diag[:, -1] += hy / (0.5 * hz[-1] / coef[:, -1])
    rows.append(idx.ravel()); cols.append(idx.ravel()); vals.append(diag.ravel())
    n = ny * nz
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


def _cell_field(fy, fz, pieces, attr):
    yc, zc = 0.5 * (fy[1:] + fy[:-1]), 0.5 * (fz[1:] + fz[:-1])
    out = np.full((yc.size, zc.size), np.nan)
    for p in pieces:
        iy = (yc > p.y0) & (yc < p.y1)
        iz = (zc > p.z0) & (zc < p.z1)
        out[np.ix_(iy, iz)] = getattr(p.material, attr)
    assert np.all(np.isfinite(out)), "grid cells outside every piece"
    return out


def _gradient(f, fy, fz):
    """Cell-centre gradient of a cell field that is 0 on the walls (one-sided at walls)."""
    yc, zc = 0.5 * (fy[1:] + fy[:-1]), 0.5 * (fz[1:] + fz[:-1])
    ye = np.concatenate([[fy[0]], yc, [fy[-1]]])
    ze = np.concatenate([[fz[0]], zc, [fz[-1]]])
    fe = np.pad(f, 1)                          # walls carry 0
    gy = (fe[2:, 1:-1] - fe[:-2, 1:-1]) / (ye[2:] - ye[:-2])[:, None]
    gz = (fe[1:-1, 2:] - fe[1:-1, :-2]) / (ze[2:] - ze[:-2])[None, :]
    return gy, gz


def poisson_seed_gj(fy, fz, pieces, z0):
    """Seed formula for GJ with Phi from a finite-volume solve of Delta Phi = 1."""
    ny, nz = fy.size - 1, fz.size - 1
    A = _operator(fy, fz, np.ones((ny, nz)))
    area = np.outer(np.diff(fy), np.diff(fz))
    phi = -spsolve(A.tocsc(), area.ravel()).reshape(ny, nz)      # -Delta phi = -1
    gy, gz = _gradient(phi, fy, fz)
    yc, zc = 0.5 * (fy[1:] + fy[:-1]), 0.5 * (fz[1:] + fz[:-1])
    G = _cell_field(fy, fz, pieces, "G")
    return 2.0 * np.sum(G * (yc[:, None] * gy + (zc[None, :] - z0) * gz) * area)


def composite_gj(fy, fz, pieces):
    """Exact composite torsional stiffness: div(G^-1 grad Psi) = -2, GJ = 2 int Psi dA."""
    G = _cell_field(fy, fz, pieces, "G")
    A = _operator(fy, fz, 1.0 / G)
    area = np.outer(np.diff(fy), np.diff(fz))
    psi = spsolve(A.tocsc(), 2.0 * area.ravel())
    return 2.0 * float(psi @ area.ravel())
