"""Tab. 5.2-5.4 of the thesis, recomputed and set beside the printed values.

All load cases of Sec. 5.3: skis A and B, m = 80 kg, slope 20 deg, k = 6.25e6
N/m^3, v = 9 and 10 m/s, traverse angles 45, 90, 135 deg and schussing.  For
every cell the printed value, ours and the difference are kept, so that the
agreement can be written down cell by cell.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

from analysis.seed_tables import seed_table
from analysis.howe import turn_radius_hard, turn_radius_soft

from ..ski import preset
from ..snow import SOFT_SNOW, ElasticSnow
from .carved_turn import CarvedTurnSolver, TurnConditions
from .knobs import MASS as MASS_KNOB, SLOPE_DEG as SLOPE_KNOB

MODEL_NAMES = {"exudyn": "exudyn", "seed": "thesis's linear-beam"}   # 'seed': Mössner's linear theory

MASS, SLOPE_DEG, K = MASS_KNOB.default, SLOPE_KNOB.default, SOFT_SNOW   # kg, deg, N/m^3 (Sec. 5.3)


@dataclass
class TableReproduction:
    """One model's Tab. 5.2-5.4: a dict per turn cell and per schuss, with seed values."""

    model: str
    turns: list[dict] = field(default_factory=list)
    schuss: list[dict] = field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"model": self.model, "turns": self.turns, "schuss": self.schuss, "seconds": self.seconds}

    def format(self) -> str:
        head = (f"Tab. 5.2-5.4 recomputed with the {MODEL_NAMES.get(self.model, self.model)} model "
                f"({self.seconds:.1f} s); each cell: ours (the thesis's value) difference")
        lines = [head, "=" * len(head)]
        lines.append(f"{'cell':<10}{'r [m]':>22}{'phi [deg]':>22}{'Fz [N]':>20}{'Mx [N m]':>22}{'contact':>20}")
        for c in self.turns:
            lines.append(
                f"{c['cell']:<10}" + "".join(
                    _cell(c[k], c[f"seed_{k}"], fmt) for k, fmt in
                    (("r", ".2f"), ("phi_deg", ".2f"), ("Fz", ".0f"), ("Mx", ".2f"), ("contact_ratio", ".2f"))))
        lines.append("")
        lines.append(f"{'cell':<10}{'r_hard [m]':>22}{'r_soft [m]':>22}{'r_seq [m]':>22}")
        for c in self.turns:
            lines.append(f"{c['cell']:<10}" + "".join(
                _cell(c[k], c[f"seed_{k}"], ".2f") for k in ("r_hard", "r_soft", "r_seq")))
        lines.append("")
        lines.append(f"{'cell':<10}{'elements':>9}{'mesh change on doubling [%]':>30}{'amplification':>15}"
                     f"{'r [%] per 1 % of':>20}")
        lines.append(f"{'':<10}{'':>9}{'r':>10}{'Mx':>10}{'phi':>10}{'1/(1-s)':>15}{'k':>10}{'v':>10}")
        for c in self.turns:
            d, k = c.get("discretization_error"), c.get("conditioning")
            mesh = "".join(f"{100 * d[q]:10.2f}" for q in ("r", "Mx", "phi")) if d else f"{'--':>10}" * 3
            cond = (f"{k['amplification']:15.2f}{k['elasticity_stiffness']:+10.2f}{k['elasticity_speed']:+10.2f}"
                    + ("  sensitive" if k["sensitive"] else "")) if k else ""
            lines.append(f"{c['cell']:<10}{c.get('elements') or '--':>9}" + mesh + cond)
        lines.append("")
        for c in self.schuss:
            lines.append(f"{c['cell']:<10} schuss contact ratio" + _cell(c["contact_ratio"], c["seed_contact_ratio"], ".2f"))
        return "\n".join(lines)


def _cell(ours, seed, fmt) -> str:
    """'ours (seed) difference': relative in % for quantities, absolute for ratios below 1.5."""
    if ours is None:
        return f"{'--':>8} ({seed:{fmt}})".rjust(22)
    if abs(seed) > 1.5:
        return f"{ours:{fmt}} ({seed:{fmt}}) {(ours - seed) / seed * 100:+.1f}%".rjust(22)
    return f"{ours:{fmt}} ({seed:{fmt}}) {ours - seed:+.2f}".rjust(22)


def seed_cells() -> list[dict]:
    """The printed values of every turn cell of Tab. 5.2-5.4, merged."""
    t52 = {(r["ski"], r["speed_m_s"], r["traverse_deg"]): r for r in seed_table("5.2")}
    t53 = {(r["ski"], r["speed_m_s"], r["traverse_deg"]): r for r in seed_table("5.3")}
    t54 = {(r["ski"], r["speed_m_s"], r["load_case"]): r for r in seed_table("5.4")}
    cells = []
    for key, r in t52.items():
        ski, v, beta = key
        c = t53[key]
        cells.append({"ski": ski, "speed": v, "traverse_deg": beta, "cell": f"{ski}/{v:g}/{beta:g}",
                      "seed_r": r["r_m"], "seed_phi_deg": r["phi_deg"], "seed_Fz": r["Fz_N"], "seed_Mx": r["Mx_Nm"],
                      "seed_L": r["L_N"], "seed_r_hard": c["r_hard_m"], "seed_r_soft": c["r_soft_m"],
                      "seed_r_seq": c["r_seq_m"],
                      "seed_contact_ratio": t54[(ski, v, f"{beta:g}")]["contact_ratio"]})
    return cells


def reproduce_tables(model: str = "exudyn", *, progress: Callable[[str], None] | None = None,
                     **solver_options) -> TableReproduction:
    """Solve every case of Tab. 5.2-5.4 with ``model`` ('exudyn' or 'seed'); ``solver_options``
    go to :class:`CarvedTurnSolver` (e.g. ``refine=False, elements=32`` for a fixed mesh,
    ``sensitivity=False`` without the conditioning)."""
    started = time.perf_counter()
    out = TableReproduction(model)
    cells = seed_cells()
    t54 = {(r["ski"], r["speed_m_s"], r["load_case"]): r for r in seed_table("5.4")}
    for ski_name in ("A", "B"):
        ski = preset(ski_name)
        solver = CarvedTurnSolver(ski, ElasticSnow(K), model=model, **solver_options)
        schuss = solver.solve(TurnConditions.from_degrees(MASS, 9.0, SLOPE_DEG, None))
        for v in (9, 10):
            out.schuss.append({"cell": f"{ski_name}/{v}", "contact_ratio": schuss.running.contact_ratio,
                               "seed_contact_ratio": t54[(ski_name, float(v), "schuss")]["contact_ratio"]})
        for cell in (c for c in cells if c["ski"] == ski_name):
            t0 = time.perf_counter()
            turn = solver.solve(TurnConditions.from_degrees(MASS, cell["speed"], SLOPE_DEG, cell["traverse_deg"]))
            run = turn.running
            cell = dict(cell, r=turn.radius, phi_deg=math.degrees(turn.edge_angle), Fz=turn.Fz, Mx=turn.Mx,
                        L=turn.lateral, contact_ratio=run.contact_ratio, max_pressure=run.max_pressure,
                        r_hard=float(turn_radius_hard(ski.sidecut_radius, turn.edge_angle)),
                        r_soft=float(turn_radius_soft(ski.sidecut_radius, ski.sidecut_depth,
                                                      run.penetration_depth(), turn.edge_angle)),
                        r_seq=turn.skiing_equation_radius, elements=turn.elements,
                        discretization_error=turn.discretization, mesh_converged=turn.mesh_converged,
                        conditioning=None if turn.conditioning is None else turn.conditioning.to_dict(),
                        seconds=time.perf_counter() - t0)
            out.turns.append(cell)
            if progress is not None:
                progress(f"{model}: {cell['cell']:<9} r = {turn.radius:6.2f} m (thesis {cell['seed_r']:.2f})  "
                         f"[{time.perf_counter() - started:5.1f} s]")
    out.seconds = time.perf_counter() - started
    return out
