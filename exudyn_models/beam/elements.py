"""The two ANCF element families: node coordinates, Exudyn items, running-surface maps.

``Beam3D``: ObjectANCFBeam with NodePointSlope23 nodes (9 coordinates: position,
lateral slope ry, normal slope rz), bending, torsion and shear; Exudyn marks
the element as still under development, so tests compare it with Hetényi's
closed form and the independent scipy solution.  ``Cable2D``: ObjectANCFCable2D
with NodePoint2DSlope1 nodes (x, z, x', z'), bending only, for a flat ski.
Both are built in the ski frame: x along the ski, z normal to the snow.
"""
from __future__ import annotations

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (NodePoint2DSlope1, NodePointSlope23, ObjectANCFBeam,
                                  ObjectANCFCable2D)

from ..foundation.kinematics import PointMaps
from .mesh import Mesh, SectionData


class _Element:
    """What both element families share: nodes from reference coordinates, local coordinates."""

    node_type = None

    @classmethod
    def add_nodes(cls, mbs, mesh: Mesh) -> list[int]:
        return [mbs.AddNode(cls.node_type(referenceCoordinates=cls.reference(x))) for x in mesh.nodes]

    @staticmethod
    def _local(mesh: Mesh, x, element, weight):
        """(x, element, s in [0, 1] along it, its length, integration weights) of material points."""
        x = np.asarray(x, dtype=float)
        element = mesh.element_of(x) if element is None else np.asarray(element)
        a, L = mesh.nodes[element], mesh.lengths[element]
        weight = np.zeros(x.size) if weight is None else np.asarray(weight, dtype=float)
        return x, element, (x - a) / L, L, weight


class Beam3D(_Element):
    """ObjectANCFBeam: linear interpolation of position and cross-section slopes."""

    coordinates_per_node = 9
    planar = False
    node_type = NodePointSlope23

    @staticmethod
    def reference(x: float) -> list[float]:
        return [x, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]

    @staticmethod
    def rigid_displacement(x: np.ndarray, lift: float, edge_angle: float) -> np.ndarray:
        """Displacement coordinates of the rigidly edged and lifted ski (per node, 9 each)."""
        c, s = np.cos(edge_angle), np.sin(edge_angle)
        q = np.zeros((x.size, 9))
        q[:, 2] = lift
        q[:, 3:6] = [0.0, c - 1.0, s]
        q[:, 6:9] = [0.0, -s, c - 1.0]
        return q.ravel()

    @staticmethod
    def add_elements(mbs, nodes, mesh: Mesh, sections: SectionData, cross_section_penalty: float = 1.0,
                     rotary_inertia: bool = True):
        """``rotary_inertia=False`` leaves the cross-section inertia out of the element (the
        time simulation gives the slopes their full mass itself, see ``slope_mass``)."""
        objects = []
        for e in range(mesh.n_elements):
            sec = exu.BeamSection()
            sec.stiffnessMatrix = np.diag([sections.EA[e], sections.GA[e], sections.GA[e], sections.GJ[e],
                                           sections.EI[e], sections.EI_lateral[e]])
            sec.massPerLength = sections.mass_per_length[e]
            sec.inertia = np.diag(sections.rotary_inertia[e]) if rotary_inertia else np.zeros((3, 3))
            objects.append(mbs.AddObject(ObjectANCFBeam(
                nodeNumbers=[nodes[e], nodes[e + 1]], length=float(mesh.lengths[e]), sectionData=sec,
                crossSectionPenaltyFactor=[cross_section_penalty] * 3)))
        return objects

    @classmethod
    def point_maps(cls, mesh: Mesh, x: np.ndarray, weight: np.ndarray | None = None,
                   element: np.ndarray | None = None) -> PointMaps:
        x, element, s, L, weight = cls._local(mesh, x, element, weight)
        n = x.size
        B = np.zeros((n, 9, 18))
        eye = np.eye(9)
        B[:, :, 0:9] = (1.0 - s)[:, None, None] * eye
        B[:, :, 9:18] = s[:, None, None] * eye
        idx = 9 * element[:, None] + np.arange(18)[None, :]
        return PointMaps(x=x, weight=weight, idx=idx, B=B, b=np.zeros((n, 9)))


class Cable2D(_Element):
    """ObjectANCFCable2D: cubic Hermite interpolation, the 2-D y axis is the ski's z axis."""

    coordinates_per_node = 4
    planar = True
    node_type = NodePoint2DSlope1

    @staticmethod
    def reference(x: float) -> list[float]:
        return [x, 0.0, 1.0, 0.0]

    @staticmethod
    def rigid_displacement(x: np.ndarray, lift: float, edge_angle: float = 0.0) -> np.ndarray:
        if edge_angle != 0.0:
            raise ValueError("the planar (Cable2D) ski cannot be edged; use the 3-D beam")
        q = np.zeros((x.size, 4))
        q[:, 1] = lift
        return q.ravel()

    @staticmethod
    def add_elements(mbs, nodes, mesh: Mesh, sections: SectionData, cross_section_penalty: float = 1.0):
        return [mbs.AddObject(ObjectANCFCable2D(
            nodeNumbers=[nodes[e], nodes[e + 1]], length=float(mesh.lengths[e]),
            bendingStiffness=float(sections.EI[e]), axialStiffness=float(sections.EA[e]),
            massPerLength=float(sections.mass_per_length[e]), useReducedOrderIntegration=2))
            for e in range(mesh.n_elements)]

    @classmethod
    def point_maps(cls, mesh: Mesh, x: np.ndarray, weight: np.ndarray | None = None,
                   element: np.ndarray | None = None) -> PointMaps:
        x, element, s, L, weight = cls._local(mesh, x, element, weight)
        S = np.column_stack([1 - 3 * s**2 + 2 * s**3, L * (s - 2 * s**2 + s**3),
                             3 * s**2 - 2 * s**3, L * (-s**2 + s**3)])
        dS = np.column_stack([(-6 * s + 6 * s**2) / L, 1 - 4 * s + 3 * s**2,
                              (6 * s - 6 * s**2) / L, -2 * s + 3 * s**2])
        n = x.size
        B = np.zeros((n, 9, 8))
        pos_x, pos_z = [0, 2, 4, 6], [1, 3, 5, 7]   # element coordinates (x, z, x', z') per node
        B[:, 0, pos_x] = S
        B[:, 2, pos_z] = S
        B[:, 6, pos_z] = -dS      # rz = (-t_z, 0, t_x)
        B[:, 8, pos_x] = dS
        b = np.zeros((n, 9))
        b[:, 4] = 1.0             # ry = (0, 1, 0)
        idx = 4 * element[:, None] + np.arange(8)[None, :]
        return PointMaps(x=x, weight=weight, idx=idx, B=B, b=b)
