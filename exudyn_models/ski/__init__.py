"""The ski: geometry and stiffness tables, presets, builders."""
from .build import sidecut_circle, ski_from_summary, stiffness_profile
from .presets import PRESETS, preset, ski_A, ski_B
from .ski import COLUMNS, Ski

__all__ = ["COLUMNS", "PRESETS", "Ski", "preset", "sidecut_circle", "ski_A", "ski_B",
           "ski_from_summary", "stiffness_profile"]
