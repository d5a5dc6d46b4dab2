"""The ski: tables along its axis, and the sidecut geometry derived from them.

Coordinates follow Mössner Sec. 5.2 (Fig. 5.1, 5.2): x along the ski axis from the
tail (x_T < 0) to the shovel (x_S > 0), origin at the binding mounting point;
y across; z normal to the running surface, upward.  All columns are SI:

    half_width     w(x)   [m]     half the width of the running surface
    thickness      d(x)   [m]
    camber         c(x)   [m]     gap between the unloaded running surface and a flat surface
    EI             EI(x)  [N m^2] flexural stiffness
    GJ             GJ(x)  [N m^2] torsional stiffness
    line_density   rho(x) [kg/m]

The contact points are the widest points behind and ahead of the waist; their
distance is the contact length L.  Sidecut D = (T + S - 2W)/4 (Eq. 5.1) and
ski radius R = L^2 / (8 D) (Eq. 5.2).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from analysis.cases import read_table, write_table
from analysis.cases.plausibility import check_ski_table

COLUMNS = ("x", "half_width", "thickness", "camber", "EI", "GJ", "line_density")


@dataclass(frozen=True, eq=False)
class Ski:
    x: np.ndarray
    half_width: np.ndarray
    thickness: np.ndarray
    camber: np.ndarray
    EI: np.ndarray
    GJ: np.ndarray
    line_density: np.ndarray
    name: str = "ski"
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self):
        arrays = {}
        for col in COLUMNS:
            a = np.array(getattr(self, col), dtype=float).ravel()
            a.setflags(write=False)
            arrays[col] = a
            object.__setattr__(self, col, a)
        n = arrays["x"].size
        for col, a in arrays.items():
            if a.size != n:
                raise ValueError(f"ski '{self.name}': column {col} has {a.size} values, x has {n}")
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise ValueError(f"ski '{self.name}': {col} is not finite at row {bad[0]} (x = {arrays['x'][bad[0]]})")
        if n < 3:
            raise ValueError(f"ski '{self.name}': needs at least 3 stations along x, got {n}")
        steps = np.diff(arrays["x"])
        if np.any(steps <= 0):
            i = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise ValueError(f"ski '{self.name}': x must increase from tail to shovel (row {i}: "
                             f"{arrays['x'][i - 1]} then {arrays['x'][i]})")
        if not arrays["x"][0] < 0 < arrays["x"][-1]:
            raise ValueError(f"ski '{self.name}': the mounting point x = 0 must lie inside the ski "
                             f"[{arrays['x'][0]}, {arrays['x'][-1]}]")
        for col in ("half_width", "EI", "GJ"):
            bad = np.flatnonzero(arrays[col] <= 0)
            if bad.size:
                raise ValueError(f"ski '{self.name}': {col} must be > 0, got {arrays[col][bad[0]]} "
                                 f"at x = {arrays['x'][bad[0]]} m")
        for col in ("thickness", "line_density"):
            bad = np.flatnonzero(arrays[col] < 0)
            if bad.size:
                raise ValueError(f"ski '{self.name}': {col} must be >= 0, got {arrays[col][bad[0]]} "
                                 f"at x = {arrays['x'][bad[0]]} m")

    # -- extent ---------------------------------------------------------------
    @property
    def x_tail(self) -> float:
        return float(self.x[0])

    @property
    def x_shovel(self) -> float:
        return float(self.x[-1])

    @property
    def length(self) -> float:
        """Projected length l of the ski [m] (Tab. 5.1)."""
        return self.x_shovel - self.x_tail

    @property
    def mass(self) -> float:
        return float(np.trapezoid(self.line_density, self.x))

    @property
    def running_surface_area(self) -> float:
        """Area A of the running surface, integral of 2 w(x) over the ski [m^2] (Tab. 5.4)."""
        return float(np.trapezoid(2.0 * self.half_width, self.x))

    # -- sidecut geometry (Eq. 5.1, 5.2) ---------------------------------------
    def _contact_indices(self) -> tuple[int, int, int]:
        """Indices of (tail contact, waist, shovel contact): the widest stations behind
        and ahead of the mounting point, and the narrowest between them."""
        rear = np.flatnonzero(self.x <= 0)
        front = np.flatnonzero(self.x >= 0)
        it = int(rear[np.argmax(self.half_width[rear])])
        is_ = int(front[np.argmax(self.half_width[front])])
        iw = it + int(np.argmin(self.half_width[it:is_ + 1]))
        return it, iw, is_

    @property
    def contact_points(self) -> tuple[float, float]:
        """(x of the tail contact point, x of the shovel contact point) [m]: the widest
        points behind and ahead of the mounting point."""
        it, _, is_ = self._contact_indices()
        return float(self.x[it]), float(self.x[is_])

    @property
    def x_waist(self) -> float:
        return float(self.x[self._contact_indices()[1]])

    @property
    def widths(self) -> tuple[float, float, float]:
        """Full widths (T, W, S) at tail contact, waist and shovel contact [m]."""
        it, iw, is_ = self._contact_indices()
        return (2 * float(self.half_width[it]), 2 * float(self.half_width[iw]),
                2 * float(self.half_width[is_]))

    @property
    def contact_length(self) -> float:
        """L: distance between the tail and shovel contact points [m]."""
        xt, xs = self.contact_points
        return xs - xt

    @property
    def sidecut_depth(self) -> float:
        """D = (T + S - 2 W) / 4 [m] (Eq. 5.1)."""
        T, W, S = self.widths
        return (T + S - 2.0 * W) / 4.0

    @property
    def sidecut_radius(self) -> float:
        """Ski radius R = L^2 / (8 D) [m] (Eq. 5.2)."""
        D = self.sidecut_depth
        if D <= 0:
            raise ValueError(f"ski '{self.name}' has no sidecut (D = {D * 1e3:.2f} mm): no ski radius")
        return self.contact_length ** 2 / (8.0 * D)

    # -- values anywhere along the ski ----------------------------------------
    def interpolate(self, column: str, xq) -> np.ndarray:
        """Piecewise-linear value of ``column`` at ``xq`` (clamped to the ski's ends)."""
        if column not in COLUMNS[1:]:
            raise KeyError(f"unknown ski column '{column}'; columns: {COLUMNS[1:]}")
        return np.interp(np.asarray(xq, dtype=float), self.x, getattr(self, column))

    # -- variants -------------------------------------------------------------
    def scaled(self, *, EI: float = 1.0, GJ: float = 1.0, name: str | None = None) -> "Ski":
        """The same ski with EI and GJ multiplied by the given factors."""
        if not (EI > 0 and GJ > 0):
            raise ValueError(f"stiffness scale factors must be > 0, got EI x {EI}, GJ x {GJ}")
        return replace(self, EI=self.EI * EI, GJ=self.GJ * GJ, name=name or self.name)

    def key_figures(self) -> dict[str, float]:
        T, W, S = self.widths
        return {"length": self.length, "contact_length": self.contact_length,
                "tail_width": T, "waist_width": W, "shovel_width": S,
                "sidecut_depth": self.sidecut_depth, "sidecut_radius": self.sidecut_radius,
                "mass": self.mass, "EI_max": float(self.EI.max()),
                "EI_mean": float(np.trapezoid(self.EI, self.x) / self.length)}

    # -- files (the ski_load columns of docs/cases.md) -----------------------
    @classmethod
    def from_csv(cls, path: str | Path, name: str | None = None) -> "Ski":
        table = read_table(path, COLUMNS, min_rows=3, strictly_increasing=("x",),
                           positive=("half_width", "EI", "GJ"), nonnegative=("thickness", "line_density"))
        check_ski_table(table)      # lengths in mm, stiffness in N mm^2 ... refused with the unit
        return cls.from_table(table, name=name or Path(path).stem)

    @classmethod
    def from_table(cls, table, name: str = "ski") -> "Ski":
        try:
            return cls(**{col: table[col] for col in COLUMNS}, name=name)
        except ValueError as exc:
            raise ValueError(f"{table.path}: {exc}") from None

    def to_csv(self, path: str | Path, *, overwrite: bool = False) -> Path:
        comments = [f"ski '{self.name}': x [m] from tail to shovel, origin at the binding mounting point;",
                    "half_width, thickness, camber [m]; EI, GJ [N m^2]; line_density [kg/m]"]
        comments += list(self.notes)
        return write_table(path, {col: getattr(self, col) for col in COLUMNS},
                           comments=comments, overwrite=overwrite)
