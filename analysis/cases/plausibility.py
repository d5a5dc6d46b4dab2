"""Plausibility of measured quantities: catch unit mistakes before any long computation.

Every quantity a user brings (docs/cases.md, SI units, angles in degrees in
files) has a physical range.  A value outside it is refused with a message that
names the file, column or parameter, the range, and the unit mistake that would
explain the value (milliseconds for seconds, grams for kilograms, millimetres
for metres, kilonewtons for newtons, radians for degrees).

- :data:`QUANTITIES`: the declared ranges and their likely unit mistakes;
- :func:`check_case`: the checks of one loaded case (run by ``load_case``), each kind's
  declared with its schema by its domain (``KindSpec.check``, :func:`check_known`,
  :func:`check_column`, :func:`check_value`);
- :func:`check_radians`, :func:`check_length`: the same at the API edge, for
  functions that take SI values (radians, metres);
- :func:`base_misfit`: after the base fit, the misfit against the declared
  noise (more than :data:`MISFIT_RATIO` times: which column may be in the wrong unit).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .schema import KINDS, Measured
from .tables import CaseError

MISFIT_RATIO = 30.0   # base rms / declared noise above which the units are suspected
UNKNOWN_MEASURED = Measured("data", "the measured column", "SI units", "another unit", "sigma")


class PlausibilityWarning(UserWarning):
    """A value or a misfit that suggests a unit mistake but may be real."""


class ImplausibleData(ValueError):
    """Data no model of the library can explain: most likely a unit mistake (the message says which)."""


@dataclass(frozen=True)
class Mistake:
    """A unit mistake: the value the user gave is ``factor`` times the SI value."""

    factor: float
    hint: str             # e.g. "grams: give kilograms"


@dataclass(frozen=True)
class Quantity:
    """A physical range [low, high] in ``unit`` and the unit mistakes that would leave it."""

    label: str
    unit: str
    low: float
    high: float
    mistakes: tuple[Mistake, ...] = ()

    def problem(self, value: float) -> str | None:
        """None when ``value`` is plausible, else the reason (with the likely mistake)."""
        value = float(value)
        if self.low <= value <= self.high:
            return None
        text = f"{self.label} {value:.4g} {self.unit} lies outside the physical range {self.low:g} .. {self.high:g} {self.unit}"
        for m in self.mistakes:
            if self.low <= value / m.factor <= self.high:
                return f"{text}; it looks like {m.hint} ({value / m.factor:.4g} {self.unit} would be plausible)"
        return f"{text}; expected {self.unit}"


MS = Mistake(1e3, "milliseconds: give seconds")
GRAMS = Mistake(1e3, "grams: give kilograms")
MM = Mistake(1e3, "millimetres: give metres")
CM = Mistake(1e2, "centimetres: give metres")
KN = Mistake(1e-3, "kilonewtons: give newtons")
KMH = Mistake(3.6, "km/h: give m/s (divide by 3.6)")

QUANTITIES: dict[str, Quantity] = {
    "mass": Quantity("mass", "kg", 5.0, 500.0, (GRAMS,)),
    "air_density": Quantity("air density", "kg/m^3", 0.3, 2.0, (Mistake(1e3, "g/m^3: give kg/m^3"),)),
    "g": Quantity("gravity", "m/s^2", 9.7, 9.9),
    "speed": Quantity("speed", "m/s", 0.1, 80.0, (KMH,)),
    # the mean speed over a course implied by the times: times in ms make it 1000x too slow
    "course_speed": Quantity("mean speed implied by the times", "m/s", 0.1, 80.0,
                             (Mistake(1e-3, "times in milliseconds: give seconds"),
                              Mistake(1e3, "distances in millimetres: give metres"))),
    "course_time": Quantity("time over the course", "s", 0.0, 1000.0, (MS,)),
    "penetration": Quantity("penetration", "m", -0.5, 0.5, (MM, CM)),
    "deflection": Quantity("deflection", "m", -0.3, 0.3, (MM, CM)),
    "ski_length": Quantity("ski length (x range)", "m", 0.3, 3.5, (MM, CM)),
    "half_width": Quantity("half width", "m", 0.005, 0.2, (MM, CM)),
    "thickness": Quantity("thickness", "m", 0.0, 0.08, (MM, CM)),
    "camber": Quantity("camber", "m", -0.15, 0.15, (MM, CM)),
    "line_density": Quantity("line density", "kg/m", 0.05, 20.0, (Mistake(1e3, "g/m: give kg/m"),)),
    "EI": Quantity("bending stiffness EI", "N m^2", 1.0, 1e4, (Mistake(1e6, "N mm^2: give N m^2"),)),
    "GJ": Quantity("torsional stiffness GJ", "N m^2/rad", 1.0, 1e4, (Mistake(1e6, "N mm^2: give N m^2"),)),
    "load": Quantity("largest load Fz", "N", 5.0, 2e4, (KN,)),
    "moment": Quantity("moment", "N m", -5e3, 5e3, (Mistake(1e3, "N mm: give N m"),)),
    "sidecut_radius": Quantity("sidecut radius", "m", 3.0, 100.0, (MM, CM)),
    "sidecut_depth": Quantity("sidecut depth", "m", 0.001, 0.1, (MM, CM)),
    "contact_length": Quantity("contact length", "m", 0.3, 3.0, (MM, CM)),
    # one run's surveyed track of a few carved turns (docs/cases.md, turn_track; Mössner, Sec. 4.3.1)
    "track_extent": Quantity("extent of a run's track", "m", 0.5, 1000.0, (MM, CM)),
}


def check_value(quantity: str, value: float, *, path=None, column: str | None = None,
                line: int | None = None, name: str | None = None) -> None:
    """Raise :class:`CaseError` when ``value`` lies outside the range of ``quantity``."""
    problem = QUANTITIES[quantity].problem(value)
    if problem:
        prefix = f"{name}: " if name else ""
        raise CaseError(prefix + problem + " (units: docs/cases.md; data that are extreme on purpose: "
                        "--no-unit-checks)", path=path, column=column, line=line)


def check_column(quantity: str, table, column: str, *, reduce: str = "each") -> None:
    """Every value of ``column`` of ``table`` (``reduce="each"``), or its largest magnitude ("max")."""
    values = np.asarray(table[column], dtype=float)
    finite = np.isfinite(values)
    if not finite.any():
        return
    if reduce == "max":
        i = int(np.argmax(np.where(finite, np.abs(values), -1.0)))
        check_value(quantity, float(values[i]), path=table.path, column=column, line=table.line_of(i))
        return
    q = QUANTITIES[quantity]
    bad = np.flatnonzero(finite & ~((values >= q.low) & (values <= q.high)))
    if bad.size:
        worst = int(bad[int(np.argmax(np.abs(values[bad])))])   # the worst value tells the unit mistake
        check_value(quantity, float(values[worst]), path=table.path, column=column, line=table.line_of(worst))


def check_degrees_column(table, column: str, *, upper: float = 90.0) -> None:
    """Angles in degrees: refuse a column whose nonzero values all lie within pi/2 (radians, not
    degrees; ``upper``: the largest angle the column may hold).  The kind checks the range itself."""
    values = np.abs(np.asarray(table[column], dtype=float))
    values = values[np.isfinite(values)]
    if values.size and values.max() > 0 and values.max() <= math.pi / 2 and values.max() < 0.1 * upper:
        raise CaseError(f"every angle is at most {values.max():.4g}: these look like radians; give degrees "
                        f"(0 .. {upper:g}; radians x 57.3)", path=table.path, column=column)


# -- the checks of a loaded case, by kind -------------------------------------------------------

def check_known(case, quantity: str, key: str) -> None:
    """The ``[known]`` constant ``key`` of ``case`` (when given) within the range of ``quantity``."""
    if case.known.get(key) is not None:
        check_value(quantity, case.known[key], path=case.toml_path, name=f"[known] {key}")


def check_track_extent(tracks) -> None:
    """The largest extent of one run's track along x or y (metres; in mm a track of 40 m spans 40000)."""
    run = np.asarray(tracks["run"])
    worst = None   # (extent [m], column, run)
    for r in np.unique(run):
        rows = np.flatnonzero(run == r)
        for column in ("x", "y"):
            values = np.asarray(tracks[column], dtype=float)[rows]
            values = values[np.isfinite(values)]
            if values.size >= 2 and (worst is None or np.ptp(values) > worst[0]):
                worst = (float(np.ptp(values)), column, r)
    if worst is not None:
        check_value("track_extent", worst[0], path=tracks.path, column=worst[1], name=f"run {worst[2]}")


def check_ski_table(ski) -> None:
    """A ski table (x, half_width, thickness, camber, EI, GJ, line_density; docs/cases.md, ski_load)."""
    check_value("ski_length", float(ski["x"][-1] - ski["x"][0]), path=ski.path, column="x")
    for column in ("half_width", "thickness", "camber", "line_density", "EI", "GJ"):
        check_column(column, ski, column)


def check_case(case) -> None:
    """Refuse a case whose values are outside what is physical for their quantity (CaseError):
    the ``check`` of its kind's schema (:class:`~analysis.cases.schema.KindSpec`)."""
    spec = KINDS.get(case.experiment)
    if spec is not None and spec.check is not None:
        spec.check(case)


# -- the API edge: SI values in functions ---------------------------------------------------------

def check_radians(value, name: str, *, lower: float = -math.pi, upper: float = math.pi) -> np.ndarray:
    """An angle [rad] in [lower, upper]; a value that is plausible only in degrees is refused.

    More than a full turn (|value| > 2 pi) is impossible as an angle here: refused with
    the conversion.  Outside [lower, upper]: refused, with the conversion when the
    value would fit as degrees.  Between pi and 2 pi (when the range allows it):
    a :class:`PlausibilityWarning` that the value may be in degrees.
    """
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if a.size == 0:
        return a
    worst = float(a.flat[int(np.argmax(np.abs(a)))])
    if abs(worst) > 2 * math.pi:
        raise ValueError(f"{name} = {worst:.6g} rad is more than a full turn: it looks like degrees; "
                         f"angles are radians here (math.radians({worst:g}) = {math.radians(worst):.6g})")
    outside = (a < lower) | (a > upper)
    if np.any(outside):
        bad = float(a[outside].flat[0])
        hint = (f"; if it is in degrees, pass math.radians({bad:g}) = {math.radians(bad):.6g}"
                if lower <= math.radians(bad) <= upper else "")
        raise ValueError(f"{name} must lie in [{lower:.4g}, {upper:.4g}] rad "
                         f"([{math.degrees(lower):.4g}, {math.degrees(upper):.4g}] deg), got {bad:.6g} rad{hint}")
    if abs(worst) > math.pi and lower <= math.radians(worst) <= upper:
        warnings.warn(f"{name} = {worst:.6g} rad is more than half a turn: if it is in degrees, "
                      f"pass math.radians({worst:g}) = {math.radians(worst):.6g}", PlausibilityWarning, stacklevel=3)
    return a


def check_length(value, name: str, quantity: str = "penetration") -> np.ndarray:
    """A length [m] inside the range of ``quantity`` (e.g. a penetration within 0.5 m): values
    plausible only in millimetres are refused with a message."""
    a = np.asarray(value, dtype=float)
    if a.size:
        worst = float(a.flat[int(np.nanargmax(np.abs(a)))]) if np.any(np.isfinite(a)) else float("nan")
        if math.isfinite(worst):
            problem = QUANTITIES[quantity].problem(worst)
            if problem:
                raise ValueError(f"{name}: {problem}")
    return a


# -- the base fit against the declared noise ---------------------------------------------------------

@dataclass(frozen=True)
class Misfit:
    """The base fit's rms against the declared noise; ``hopeless`` when the model explains nothing."""

    ratio: float
    hopeless: bool
    message: str


def base_misfit(kind: str, rms: float, sigma: float | None, data: Sequence[float] | None = None,
                *, source: str = "") -> Misfit | None:
    """None when the base rms is within :data:`MISFIT_RATIO` times the declared noise ``sigma``.

    Otherwise a :class:`Misfit` whose message names the column that may be in the
    wrong unit.  ``hopeless``: also the misfit is at least half the measured signal
    (rms of ``data``): the model explains almost nothing of the data, which no
    effect of the library repairs.
    """
    if sigma is None or not (sigma > 0) or not math.isfinite(rms) or rms <= MISFIT_RATIO * sigma:
        return None
    ratio = rms / sigma
    signal = float(np.sqrt(np.mean(np.square(data)))) if data is not None and len(data) else float("nan")
    hopeless = bool(math.isfinite(signal) and rms >= 0.5 * signal)
    spec = KINDS.get(kind)
    measured = spec.measured if spec is not None and spec.measured is not None else UNKNOWN_MEASURED
    table, column, unit, wrong, noise_key = (measured.table, measured.columns, measured.unit, measured.wrong,
                                             measured.noise)
    where = f"{source}: " if source else ""
    message = (f"{where}the base model misses the data by {ratio:.3g} x the declared noise {noise_key} = {sigma:.3g} {unit} "
               f"(rms {rms:.4g} {unit}): check that column {column} of the {table} table is in {unit} "
               f"(not {wrong}) and that {noise_key} is right (docs/cases.md)")
    if hopeless:
        message += "; the misfit is as large as the measured signal, so no effect can repair it"
    else:
        message += "; if both are, a strong missing effect may explain it"
    return Misfit(ratio=ratio, hopeless=hopeless, message=message)
