"""One flexible ski for time simulation: ANCF beam elements placed in the frame, and its mass.

The ski is the 3-D ObjectANCFBeam of the static model (``beam.elements.Beam3D``,
same mesh and section data), but placed anywhere: its reference configuration
is the straight ski turned to the heading psi and rolled onto its edge by phi
about its own axis, with the binding (x = 0 of the ski table) at
``Placement.position``.  A rigid motion of the reference configuration is
stress-free, and the foundation's maps (u = B q + b) do not depend on it.

Edge angle convention of the time simulation: phi > 0 puts the ski on its
*left* edge (the y > 0 side of the ski, to the left of its heading), so that it
turns counter-clockwise, toward the fall line when it starts on a traverse
(Mössner Sec. 4.2.1: the track angle beta grows from 0 to 180 deg through a turn).
The static ``SkiSystem`` uses the other sign (phi > 0: right edge).

Mass: ObjectANCFBeam's own: the translational mass (massPerLength) and the
rotary inertia of the cross-section (``beam.mesh.section_data``).  That
inertia acts on the rotation of the cross-section only, so the three
cross-section deformation modes of every node (stretch and shear of the slopes,
held by the element's penalty stiffness) are massless: the mass matrix is
singular and Exudyn cannot compute consistent accelerations, so time
integration starts from zero accelerations (``computeInitialAccelerations``
off, see ``snow_system.solver_settings``) and a co-simulation keeps the
accelerations across communication points.  Giving the slopes the full
continuum inertia int rho (y ry + z rz)^2 dA instead made these modes very
stiff and slowed Newton's iteration three-fold without changing the results
(tested: headings equal to 5 digits), so it is not done.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from exudyn.itemInterface import NodePointSlope23

from ..beam.elements import Beam3D
from ..beam.mesh import BOOT_HALF_LENGTH, Mesh, make_mesh, section_data
from ..foundation import PointMaps
from .knobs import SLEDGE_ELEMENTS
from ..ski import Ski

COORDINATES_PER_NODE = Beam3D.coordinates_per_node


@dataclass(frozen=True)
class Placement:
    """Binding position [m] in the simulation frame, heading psi and edge angle phi [rad].

    psi turns the ski's axis from the frame's x toward y; phi > 0 puts it on its left edge.
    """

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    heading: float = 0.0
    edge_angle: float = 0.0

    def __post_init__(self):
        if len(self.position) != 3 or not all(math.isfinite(v) for v in self.position):
            raise ValueError(f"placement position must be three finite numbers, got {self.position!r}")
        if not math.isfinite(self.heading):
            raise ValueError(f"placement heading must be finite, got {self.heading!r}")
        if not -math.pi / 2 < self.edge_angle < math.pi / 2:
            raise ValueError(f"edge angle must lie strictly between -90 and 90 deg, got "
                             f"{math.degrees(self.edge_angle):.4g} deg")

    def rotation(self) -> np.ndarray:
        """R = Rz(psi) Rx(-phi): the ski's axes (x along, y to the left, z normal) in the frame."""
        c, s = math.cos(self.heading), math.sin(self.heading)
        cr, sr = math.cos(-self.edge_angle), math.sin(-self.edge_angle)
        Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        return Rz @ Rx


class FlexibleSki:
    """A ski table meshed into ANCF beam elements and placed in the frame.

    ``elements`` beam elements, ``gauss`` foundation points per element,
    ``commit_spacing`` [m] the station spacing at which a groove is written.
    """

    def __init__(self, ski: Ski, placement: Placement = Placement(), *, elements: int = SLEDGE_ELEMENTS.default, gauss: int = 4,
                 boot_half_length: float = BOOT_HALF_LENGTH, name: str | None = None):
        self.ski, self.placement, self.name = ski, placement, name or ski.name
        self.gauss = int(gauss)
        if self.gauss < 1:
            raise ValueError(f"gauss points per element must be >= 1, got {gauss}")
        self.boot_half_length = float(boot_half_length)
        self.mesh: Mesh = make_mesh(ski, elements, self.boot_half_length)
        self.sections = section_data(ski, self.mesh)
        self.n_nodes = self.mesh.nodes.size
        self.n_coordinates = COORDINATES_PER_NODE * self.n_nodes
        R = placement.rotation()
        p0 = np.asarray(placement.position, dtype=float)
        ref = np.zeros((self.n_nodes, 9))
        ref[:, 0:3] = p0[None, :] + self.mesh.nodes[:, None] * R[:, 0][None, :]
        ref[:, 3:6] = R[:, 1]
        ref[:, 6:9] = R[:, 2]
        self.q_ref = ref.ravel()
        self.offset = 0                   # first coordinate of this ski in the snow object's vector
        self.nodes: list[int] = []
        self.elements_: list[int] = []
        x, w, el, _ = self.mesh.gauss_points(self.gauss)
        self.maps = Beam3D.point_maps(self.mesh, x, w, el)
        self.rho = self.sections.mass_per_length[el]            # Exudyn's mass per length at the points

    # -- Exudyn items ---------------------------------------------------------------------
    def add_to(self, mbs) -> None:
        """Add the nodes (reference = the placed ski) and the ANCF elements to ``mbs``."""
        ref = self.q_ref.reshape(-1, 9)
        self.nodes = [mbs.AddNode(NodePointSlope23(referenceCoordinates=list(r))) for r in ref]
        self.elements_ = Beam3D.add_elements(mbs, self.nodes, self.mesh, self.sections)

    @property
    def binding_node(self) -> int:
        return self.nodes[self._binding_node()]

    @property
    def binding_index(self) -> int:
        """First coordinate of the binding node in the ski's own coordinate vector."""
        return COORDINATES_PER_NODE * self._binding_node()

    def _binding_node(self) -> int:
        """The mesh's node at the binding (kept: read at every communication step of the FMUs)."""
        mesh = self.mesh
        cached = self.__dict__.get("_binding")
        if cached is None or cached[0] is not mesh:
            cached = self.__dict__["_binding"] = (mesh, mesh.binding_node)
        return cached[1]

    # -- maps with global indices -----------------------------------------------------------
    def shifted(self, maps: PointMaps) -> PointMaps:
        return PointMaps(x=maps.x, weight=maps.weight, idx=maps.idx + self.offset, B=maps.B, b=maps.b)

    def point_maps(self, x: np.ndarray, weight: np.ndarray | None = None) -> PointMaps:
        """Maps of points at ``x`` along the ski (global indices)."""
        return self.shifted(Beam3D.point_maps(self.mesh, np.asarray(x, dtype=float), weight))

    def stations(self, spacing: float) -> np.ndarray:
        """Stations from tail to shovel no farther apart than ``spacing`` [m]."""
        n = max(2, int(math.ceil(self.ski.length / spacing)) + 1)
        return np.linspace(self.ski.x_tail, self.ski.x_shovel, n)

    def boot_maps(self) -> PointMaps:
        """Gauss points on the boot region -a <= x <= a (global indices), or the binding point."""
        a = self.boot_half_length
        if a > 0:
            nodes = self.mesh.nodes
            elements = np.flatnonzero((nodes[:-1] >= -a - 1e-12) & (nodes[1:] <= a + 1e-12))
            bx, bw, bel, _ = self.mesh.gauss_points(self.gauss + 2, elements)
            return self.shifted(Beam3D.point_maps(self.mesh, bx, bw, bel))
        return self.point_maps(np.array([0.0]), np.array([1.0]))

    # -- mass ------------------------------------------------------------------------------
    @property
    def mass(self) -> float:
        """Mass of the ski as meshed (Exudyn's mass per length times element lengths) [kg]."""
        return float(np.sum(self.sections.mass_per_length * self.mesh.lengths))

    def gravity_matrix(self) -> np.ndarray:
        """(n_coordinates, 3): generalized force of a unit body acceleration field, sum W rho B_r0^T.

        Exact for the element's linear interpolation with >= 2 Gauss points, hence
        consistent with Exudyn's translational mass matrix: Q = G a for gravity a.
        """
        m = self.maps
        contrib = np.einsum("gij,g->gji", m.B[:, 0:3, :], m.weight * self.rho)   # (n, m_e, 3)
        G = np.zeros((self.n_coordinates, 3))
        np.add.at(G, m.idx, contrib)
        return G
