"""The snow surface remembers its groove: a snow law's memory on a grid fixed to the snow.

A law with memory (:class:`~exudyn_models.snow.HypoplasticSnow`) keeps a state
per material point of the *snow* -- for the hypoplastic law the deepest
penetration e_max and its pressure p_max.  When the ski moves, the rear of the
ski runs over snow the shovel and the waist have already pressed, so the
state must live on the snow, not on the ski (abstract 6.7: "the rear part of
the ski keeps nearly the same penetration depth as the part with maximum
load").  ``SnowGroove`` holds it on a square grid in the snow surface
(coordinates X, Y in the slope plane, node spacing ``cell`` [m]), stored as
tiles of tile x tile nodes created where the ski goes; untouched snow has the
law's initial state.

* ``sample(X, Y)``: the state at any points, bilinear in the four surrounding
  nodes (the penetration of a flat running surface is linear across the ski,
  Eq. 5.7, and so is the groove it leaves: bilinear interpolation is exact
  there, except within one cell of the groove's edges);
* ``update(i, j, e)``: after a converged step, node (i, j) (at X = i cell,
  Y = j cell) takes ``law.updated_state(e, state)`` for the penetration e the
  ski has there.

Saving and restoring (an FMU's state) preserves the tiles in their order of
creation, so that a restored groove continues bit for bit.  ``checkpoint()``
and ``rollback()`` return to an earlier groove without copying all of it (a
step that fails): the groove then keeps a copy of each tile only when the
first write after the checkpoint touches it.

The state's penetrations are those of the law (normal to the running
surface, Eq. 5.7); a groove pressed at one edge angle and read at another is
read without converting (the skis here keep their edge angle).
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from .base import SnowLaw


#: the grid's node spacing [m] by default: with the stiff unloading of the hypoplastic law the
#: pressure under the rear of a ski follows the groove's bilinear cells, and at 1 cm their kinks
#: cost Newton four times the Jacobians and moved the sledge's heading after 3 s by 0.6 deg against
#: finer grids (docs/dynamics.md, "The groove's grid")
GROOVE_CELL = 2.5e-3


class SnowGroove:
    """Memory of ``law`` on a grid of spacing ``cell`` [m] in the snow surface.

    Storage: tiles of ``tile`` x ``tile`` nodes in one array ``store`` (slot 0 is
    a tile of undisturbed snow) and a dense table from tile coordinates to slots,
    so that reading many points is a single gather (the foundation reads the
    groove at every strip of every integration point in every Newton iteration).
    """

    def __init__(self, law: SnowLaw, cell: float = GROOVE_CELL, tile: int = 32):
        if not law.has_memory:
            raise ValueError(f"SnowGroove: the law {law.describe()} has no memory to keep")
        if not (cell > 0 and np.isfinite(cell)):
            raise ValueError(f"SnowGroove: cell must be a positive length in m, got {cell!r}")
        self.law, self.cell, self.tile = law, float(cell), int(tile)
        template = law.initial_state((1,))
        if not dataclasses.is_dataclass(template):
            raise TypeError("SnowGroove: the law's state must be a dataclass of arrays")
        self._state_type = type(template)
        self.fields = tuple(f.name for f in dataclasses.fields(template))
        self._initial = np.array([float(np.ravel(getattr(template, f))[0]) for f in self.fields])
        self.clear()

    def clear(self) -> None:
        """Forget everything: the snow is undisturbed."""
        self.store = self._new_tiles(1)
        self.n_slots = 1
        self.keys: list[tuple[int, int]] = [(0, 0)]        # keys[slot]; slot 0 is the virgin tile
        self.table = np.zeros((0, 0), dtype=np.int64)       # slot of tile (ti - t0, tj - u0)
        self.t0 = self.u0 = 0
        self._mark: tuple[int, dict[int, np.ndarray]] | None = None

    # -- a cheap way back (a failed step) ------------------------------------------------------
    def checkpoint(self) -> None:
        """Remember the groove as it is now, for :meth:`rollback` (replaces an earlier checkpoint)."""
        self._mark = (self.n_slots, {})

    def rollback(self) -> None:
        """Return to the groove of the last :meth:`checkpoint`, bit for bit (tiles, their order)."""
        if self._mark is None:
            raise RuntimeError("SnowGroove.rollback: no checkpoint since the groove was created, "
                               "cleared or restored")
        n, saved = self._mark
        for slot, data in saved.items():
            self.store[slot] = data
        for a, b in self.keys[n:]:
            self.table[a - self.t0, b - self.u0] = 0
        self.store[n:self.n_slots] = self._initial[None, :, None, None]
        del self.keys[n:]
        self.n_slots = n
        self._mark = (n, {})

    def _new_tiles(self, k: int) -> np.ndarray:
        return np.broadcast_to(self._initial[None, :, None, None],
                               (k, len(self.fields), self.tile, self.tile)).copy()

    @property
    def tiles(self) -> dict[tuple[int, int], np.ndarray]:
        """The stored tiles by tile coordinates (views into the store)."""
        return {self.keys[k]: self.store[k] for k in range(1, self.n_slots)}

    # -- the slot table -------------------------------------------------------------------
    def _slots(self, ti: np.ndarray, tj: np.ndarray) -> np.ndarray:
        """Slots of tiles (ti, tj); 0 (undisturbed snow) where none is stored."""
        a, b = ti - self.t0, tj - self.u0
        n, m = self.table.shape
        if n == 0 or m == 0:
            return np.zeros(ti.shape, dtype=np.int64)
        ac, bc = np.clip(a, 0, n - 1), np.clip(b, 0, m - 1)
        found = self.table.take(ac * m + bc)
        return np.where((ac == a) & (bc == b), found, 0)

    def _create(self, ti: np.ndarray, tj: np.ndarray, keep_order: bool = False) -> None:
        """Make sure tiles (ti, tj) exist; new ones get slots in the order of (ti, tj), or in the
        order given with ``keep_order``."""
        lo_i, hi_i = int(ti.min()), int(ti.max())
        lo_j, hi_j = int(tj.min()), int(tj.max())
        if self.table.size == 0:
            self.t0, self.u0 = lo_i, lo_j
            self.table = np.zeros((hi_i - lo_i + 1, hi_j - lo_j + 1), dtype=np.int64)
        else:
            t0, u0 = min(self.t0, lo_i), min(self.u0, lo_j)
            t1 = max(self.t0 + self.table.shape[0] - 1, hi_i)
            u1 = max(self.u0 + self.table.shape[1] - 1, hi_j)
            if (t0, u0) != (self.t0, self.u0) or (t1 - t0 + 1, u1 - u0 + 1) != self.table.shape:
                table = np.zeros((t1 - t0 + 1, u1 - u0 + 1), dtype=np.int64)
                table[self.t0 - t0:self.t0 - t0 + self.table.shape[0],
                      self.u0 - u0:self.u0 - u0 + self.table.shape[1]] = self.table
                self.table, self.t0, self.u0 = table, t0, u0
        ncol = self.table.shape[1]
        cell = (ti - self.t0) * ncol + (tj - self.u0)
        absent = self.table.take(cell) == 0
        if not absent.any():
            return
        cell = cell[absent]
        new, first = np.unique(cell, return_index=True)
        if keep_order:
            new = cell[np.sort(first)]
        missing = [(int(k) // ncol + self.t0, int(k) % ncol + self.u0) for k in new]
        need = self.n_slots + len(missing)
        if need > self.store.shape[0]:
            grown = self._new_tiles(max(need, 2 * self.store.shape[0]))
            grown[:self.n_slots] = self.store[:self.n_slots]
            self.store = grown
        for a, b in missing:
            self.table[a - self.t0, b - self.u0] = self.n_slots
            self.keys.append((a, b))
            self.n_slots += 1

    def _locate(self, i: np.ndarray, j: np.ndarray):
        T = self.tile
        if T & (T - 1) == 0:                    # a power of two: floor division is a shift
            b = T.bit_length() - 1
            return i >> b, j >> b, i & (T - 1), j & (T - 1)
        ti, tj = np.floor_divide(i, T), np.floor_divide(j, T)
        return ti, tj, i - ti * T, j - tj * T

    # -- reading ------------------------------------------------------------------------
    def sample(self, X: np.ndarray, Y: np.ndarray) -> Any:
        """The law's state at snow points (X, Y) [m] (any shape), bilinear between nodes."""
        X, Y = np.asarray(X, dtype=float), np.asarray(Y, dtype=float)
        if self.n_slots == 1:
            return self.law.initial_state(X.shape)
        gx, gy = X / self.cell, Y / self.cell
        i0, j0 = np.floor(gx).astype(np.int64), np.floor(gy).astype(np.int64)
        fx, fy = gx - i0, gy - j0
        ii = np.stack([i0, i0 + 1, i0, i0 + 1])
        jj = np.stack([j0, j0, j0 + 1, j0 + 1])
        ti, tj, li, lj = self._locate(ii, jj)
        # one flat gather per field (read in every Newton iteration: the corners' offsets in the store)
        T = self.tile
        flat = self.store.reshape(-1)
        at = (self._slots(ti, tj) * len(self.fields) * T + li) * T + lj
        gx, hx, gy, hy = 1 - fx, fx, 1 - fy, fy
        w = (gx * gy, hx * gy, gx * hy, hx * hy)
        out = {}
        for k, f in enumerate(self.fields):
            v = flat.take(at + k * T * T)
            out[f] = w[0] * v[0] + w[1] * v[1] + w[2] * v[2] + w[3] * v[3]
        return self._state_type(**out)

    def node_state(self, i: np.ndarray, j: np.ndarray) -> Any:
        i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
        ti, tj, li, lj = self._locate(i, j)
        slots = self._slots(ti, tj)
        return self._state_type(**{f: self.store[slots, k, li, lj].copy() for k, f in enumerate(self.fields)})

    # -- writing ------------------------------------------------------------------------
    def update(self, i: np.ndarray, j: np.ndarray, e: np.ndarray) -> None:
        """Nodes (i, j) (distinct) take ``law.updated_state(e, state)`` for penetrations e [m]."""
        i, j = np.asarray(i, dtype=np.int64).ravel(), np.asarray(j, dtype=np.int64).ravel()
        e = np.asarray(e, dtype=float).ravel()
        if i.size == 0:
            return
        ti, tj, li, lj = self._locate(i, j)
        self._create(ti, tj)
        slots = self._slots(ti, tj)
        if self._mark is not None:
            n, saved = self._mark
            for slot in np.unique(slots[slots < n]).tolist():
                if slot not in saved:
                    saved[slot] = self.store[slot].copy()
        old = self._state_type(**{f: self.store[slots, k, li, lj] for k, f in enumerate(self.fields)})
        new = self.law.updated_state(e, old)
        for k, f in enumerate(self.fields):
            self.store[slots, k, li, lj] = np.asarray(getattr(new, f), dtype=float)

    # -- extent, totals ---------------------------------------------------------------------
    def pressed_nodes(self) -> tuple[np.ndarray, np.ndarray, Any]:
        """(X, Y, state) of every stored node whose state differs from undisturbed snow."""
        xs, ys, vals = [], [], []
        T = self.tile
        for k in range(1, self.n_slots):
            a, b = self.keys[k]
            data = self.store[k]
            changed = np.any(data != self._initial[:, None, None], axis=0)
            li, lj = np.nonzero(changed)
            xs.append((a * T + li) * self.cell)
            ys.append((b * T + lj) * self.cell)
            vals.append(data[:, li, lj])
        if not xs:
            empty = np.zeros(0)
            return empty, empty, self.law.initial_state((0,))
        v = np.concatenate(vals, axis=1)
        return (np.concatenate(xs), np.concatenate(ys),
                self._state_type(**{f: v[k] for k, f in enumerate(self.fields)}))

    # -- state for save/restore ------------------------------------------------------------
    def get_arrays(self) -> dict[str, np.ndarray]:
        """The whole memory as float arrays (for an FMU state)."""
        keys = np.array(self.keys[1:], dtype=float).reshape(-1, 2)
        return {"groove_keys": keys, "groove_data": self.store[1:self.n_slots].copy(),
                "groove_cell": np.array([self.cell, float(self.tile)])}

    def set_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        keys = np.asarray(arrays["groove_keys"], dtype=float).reshape(-1, 2)
        data = np.asarray(arrays["groove_data"], dtype=float)
        cell = np.asarray(arrays["groove_cell"], dtype=float).ravel()
        if cell.size != 2 or cell[0] != self.cell or int(cell[1]) != self.tile:
            raise ValueError(f"SnowGroove: the saved groove has cell {cell[:1]} m / tile {cell[1:]}, "
                             f"this one {self.cell} m / {self.tile}")
        if data.shape != (keys.shape[0], len(self.fields), self.tile, self.tile):
            raise ValueError(f"SnowGroove: the saved groove data has shape {data.shape}, expected "
                             f"({keys.shape[0]}, {len(self.fields)}, {self.tile}, {self.tile})")
        self.clear()
        if keys.shape[0]:
            ki = keys.astype(np.int64)
            self._create(ki[:, 0], ki[:, 1], keep_order=True)
            slots = self._slots(ki[:, 0], ki[:, 1])
            self.store[slots] = data

    def copy(self) -> "SnowGroove":
        other = SnowGroove(self.law, self.cell, self.tile)
        other.set_arrays(self.get_arrays())
        return other
