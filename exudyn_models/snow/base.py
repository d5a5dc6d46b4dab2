"""The interface every snow law implements.

A snow law gives the pressure p [Pa] on the running surface as a function of
the penetration e [m], measured normal to the running surface (Eq. 5.7), and
the derivative dp/de the solvers need.  Laws with memory (the snow keeps its
deformation) carry a state per material point of the snow, which the solver
commits after each converged load step or time step.

A law declares its constants once, as :class:`analysis.knobs.Knob` objects in
``constants`` (name, SI unit, default, bounds, the thesis reference), and is
entered in the law registry by ``@register_snow_law`` (:mod:`.registry`): its
validation, the command line's ``--snow`` choices and ``--snow-<constant>``
options, the FMU parameters, the sweep parameters of the carved turn and the
table of docs/ski.md are generated from that.  docs/contributing.md shows a
new law in one file.

The law modules of this package import numpy inside their methods, not at the
top: the command line builds its options from the registry, and its ``--help``
imports no numpy (tests/skisnow/test_startup.py).

The foundation integrates any memoryless law across the width of the ski by
Gauss-Legendre quadrature on the contact segment, which is exact for the
linear law of Eq. 5.6 and reproduces the closed forms f3, m3 of Sec. 5.2.
"""
from __future__ import annotations

import math
from typing import Any, ClassVar

from analysis.knobs import Knob, knob_named


class SnowLaw:
    """Base class: pressure p(e) [Pa] and dp/de [Pa/m] for penetration e [m]."""

    #: True when the pressure depends on the loading history (then ``state`` is used).
    has_memory: bool = False
    #: True when the snow also pulls (e < 0 gives p < 0); only test foundations do.
    two_sided: bool = False
    #: The law's name in the registry, files, the command line and the FMU (registered laws),
    #: a short name for reports (others).
    name: str = "snow"
    #: The constants of the law, each declared once (name, SI unit, default, bounds, reference);
    #: the constructor takes them as keywords.
    constants: ClassVar[tuple[Knob, ...]] = ()
    #: True when first loading follows p = stiffness() e exactly (Eq. 5.6); the thesis's
    #: linear theory (``SeedBVP``) takes such laws only.
    linear: bool = False
    #: Gauss-Legendre points per smooth piece of the contact segment.  Two are exact
    #: for laws linear in e; smooth nonlinear laws want more.
    quadrature_points: int = 8

    def pressure(self, e: np.ndarray, state: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Return (p, dp/de) at penetrations ``e`` (same shape)."""
        raise NotImplementedError

    # -- memory ------------------------------------------------------------------
    def initial_state(self, shape: tuple[int, ...]) -> Any:
        """The state of undisturbed snow at points of the given shape."""
        return None

    def updated_state(self, e: np.ndarray, state: Any) -> Any:
        """The state after a converged step that ended with penetrations ``e``."""
        return state

    # -- contact edge ---------------------------------------------------------------
    def contact_pressure(self, state: Any = None) -> float:
        """Pressure just inside a contact edge, lim p(e) for e -> 0+ [Pa].

        Zero for continuous laws; a law with a threshold (p = a + b e) returns a.
        The foundation needs it for the derivative of the width integral with
        respect to the moving contact edge.
        """
        return 0.0

    def at_edge_angle(self, edge_angle: float) -> "SnowLaw":
        """The law for a ski edged at ``edge_angle`` [rad]; laws that do not depend on it return self."""
        return self

    def breakpoints(self) -> tuple[float, ...]:
        """Penetrations e > 0 [m] where p(e) has a kink; the width integral is split there."""
        return ()

    def stiffness(self) -> float:
        """dp/de [N/m^3] on first loading beyond the contact edge: k of Eq. 5.6 for the linear
        laws; the stiffness of the snow wall (``SideGuidance``) when none is given."""
        raise ValueError(f"the law {self.describe()} does not say its stiffness; give it where it is needed")

    def parameters(self) -> dict[str, float]:
        """The law's constants (SI) for reports and files."""
        return {knob.name: getattr(self, knob.name) for knob in self.constants}

    # -- the declared constants -------------------------------------------------------------
    @classmethod
    def knob(cls, name: str) -> Knob:
        """The declaration of constant ``name``."""
        return knob_named(cls.constants, name, f"snow law '{cls.name}'", noun="constant")

    @classmethod
    def checked(cls, name: str, value) -> float:
        """``value`` of constant ``name`` after its declared bounds, or a one-line ``ValueError``
        naming the law and the constant."""
        return cls.knob(name).validate(value, owner=cls.__name__)

    @classmethod
    def from_constants(cls, **values) -> "SnowLaw":
        """The law with the given constants (declared names only; the others at their defaults)."""
        known = {k.name for k in cls.constants}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"snow law '{cls.name}' has no constant(s) {unknown}; "
                             f"its constants: {', '.join(sorted(known)) or 'none'}")
        return cls(**values)

    @classmethod
    def from_document(cls, doc: dict) -> "SnowLaw":
        """The law from a snow-law JSON document ``{"law": name, <constant>: value, ...}``."""
        return cls.from_constants(**{k: v for k, v in doc.items() if k != "law"})

    def describe(self) -> str:
        args = ", ".join(f"{k}={v:.4g}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"

    def __repr__(self) -> str:
        return self.describe()


def check_positive(name: str, value: float, law: str) -> float:
    value = float(value)
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{law}: {name} must be a positive finite number, got {value}")
    return value
