"""Exudyn assembly of the ski: ANCF elements, mesh, loads, the system on snow."""
from .loads import G, BootLoad
from .mesh import BOOT_HALF_LENGTH, Mesh, make_mesh, section_data
from .ski_system import SkiSystem

__all__ = ["BOOT_HALF_LENGTH", "G", "BootLoad", "Mesh", "SkiSystem", "make_mesh", "section_data"]
