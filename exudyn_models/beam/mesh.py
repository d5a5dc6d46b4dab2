"""Finite-element mesh along the ski and the section data of its elements."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ski import Ski

BOOT_HALF_LENGTH = 0.15  # m: the skier's loads act on -0.15 <= x <= 0.15 (Sec. 5.2)


@dataclass(frozen=True)
class Mesh:
    """Nodes along x from tail to shovel; the binding (x = 0) and the boot edges are nodes."""

    nodes: np.ndarray

    @property
    def n_elements(self) -> int:
        return self.nodes.size - 1

    @property
    def lengths(self) -> np.ndarray:
        return np.diff(self.nodes)

    @property
    def binding_node(self) -> int:
        return int(np.argmin(np.abs(self.nodes)))

    def element_of(self, x: np.ndarray) -> np.ndarray:
        """Index of the element containing each x (ends inclusive)."""
        return np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, self.n_elements - 1)

    def gauss_points(self, per_element: int, elements: np.ndarray | None = None):
        """(x, weight, element, xi in [-1, 1]) of Gauss-Legendre points on the elements."""
        xi, wq = np.polynomial.legendre.leggauss(per_element)
        elements = np.arange(self.n_elements) if elements is None else np.asarray(elements)
        a, L = self.nodes[elements], self.lengths[elements]
        x = (a[:, None] + 0.5 * L[:, None] * (xi[None, :] + 1.0)).ravel()
        weight = (0.5 * L[:, None] * wq[None, :]).ravel()
        element = np.repeat(elements, per_element)
        return x, weight, element, np.tile(xi, elements.size)


def make_mesh(ski: Ski, elements: int = 32, boot_half_length: float = BOOT_HALF_LENGTH) -> Mesh:
    """About ``elements`` equal-ish elements, with nodes at x_T, -a, 0, a, x_S."""
    if elements < 4:
        raise ValueError(f"the ski needs at least 4 elements, got {elements}")
    fixed = [ski.x_tail, 0.0, ski.x_shovel]
    if ski.x_tail < -boot_half_length and boot_half_length < ski.x_shovel:
        fixed += [-boot_half_length, boot_half_length]
    fixed = np.unique(fixed)
    spans = np.diff(fixed)
    counts = np.maximum(1, np.round(elements * spans / spans.sum()).astype(int))
    nodes = [fixed[0]]
    for a, b, n in zip(fixed[:-1], fixed[1:], counts):
        nodes.extend(np.linspace(a, b, n + 1)[1:])
    return Mesh(np.array(nodes))


@dataclass(frozen=True)
class SectionData:
    """Per-element section data [SI], averaged over each element.

    EI and GJ are averaged as compliances (the mean of 1/EI), which is what a
    beam element's flexibility sees.  The ski's axial, shear and lateral
    stiffnesses are not in the table; they follow from an equivalent
    homogeneous rectangle of the element's width and thickness (E = 12 EI /
    (b d^3), G = E / 2.6, shear factor 5/6).  They only keep the 3-D element
    well posed: the ski is orders of magnitude stiffer in those directions.
    ObjectANCFBeam is shear deformable, so the 3-D ski is a Timoshenko beam,
    slightly softer than the Euler-Bernoulli beam of Eq. 5.8 (about 0.3 % at the
    centre of a point-loaded ski on soft snow).  ``shear_factor`` scales GA;
    Exudyn's Newton iteration for ObjectANCFBeam was seen to fail when GA was
    raised tenfold to approach Euler-Bernoulli, so 1 is the default.
    """

    EI: np.ndarray
    GJ: np.ndarray
    EA: np.ndarray
    GA: np.ndarray
    EI_lateral: np.ndarray
    mass_per_length: np.ndarray
    rotary_inertia: np.ndarray  # (n, 3) per length: (yy+zz, zz, yy) second moments times density


def section_data(ski: Ski, mesh: Mesh, points: int = 8, shear_factor: float = 1.0) -> SectionData:
    x, w, element, _ = mesh.gauss_points(points)
    L = mesh.lengths

    def average(values, harmonic=False):
        v = 1.0 / values if harmonic else values
        out = np.bincount(element, weights=w * v, minlength=mesh.n_elements) / L
        return 1.0 / out if harmonic else out

    EI = average(ski.interpolate("EI", x), harmonic=True)
    GJ = average(ski.interpolate("GJ", x), harmonic=True)
    width = 2.0 * average(ski.interpolate("half_width", x))
    d = np.maximum(average(ski.interpolate("thickness", x)), 1e-3)
    E = 12.0 * EI / (width * d ** 3)
    EA = E * width * d
    GA = shear_factor * 5.0 / 6.0 * E / 2.6 * width * d
    EI_lateral = EI * (width / d) ** 2
    rho = average(ski.interpolate("line_density", x))
    density = rho / (width * d)
    Iyy, Izz = width * d ** 3 / 12.0, d * width ** 3 / 12.0
    inertia = np.column_stack([density * (Iyy + Izz), density * Izz, density * Iyy])
    return SectionData(EI, GJ, EA, GA, EI_lateral, rho, inertia)
