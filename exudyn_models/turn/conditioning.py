"""How well the carved turn's radius is determined: the conditioning of its fixed point.

The turn is the fixed point r = r_model(r; p) of the map from a radius to the
loads of Eq. 5.10-5.13 and back to the radius of the loaded edge (Sec. 5.2),
p the speed v, the mass m (the load) and the snow stiffness k.  With the
slope s = dr_model/dr at the fixed point, the implicit function theorem gives

    dr/dp = (dr_model/dp) / (1 - s),

so A = 1/(1 - s) is the fixed point's condition number: any change of r_model
(a parameter, or a model difference) is amplified A times in r.  Near the
limiting speed s approaches 1.  Each partial derivative is one static solve at
a perturbed argument (relative step ``step``), so a turn's conditioning costs
four static solves (the fixed point's own evaluation is the base point).  ``SENSITIVE`` is the amplification above which a radius
is flagged (calibrated on Tab. 5.2-5.4, see docs/ski.md).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, replace

from .knobs import MASS, SPEED

SENSITIVE = 4.0


@dataclass
class Conditioning:
    """Slope of the map, amplification, derivatives [SI] and elasticities (% of r per %)."""

    slope: float                 # s = dr_model/dr at the fixed point
    amplification: float         # A = 1/(1 - s)
    dr_dspeed: float             # m per m/s
    dr_dmass: float              # m per kg (all loads scale with the mass)
    dr_dstiffness: float         # m per (N/m^3) for ElasticSnow; per unit factor for other laws
    elasticity_speed: float      # (v/r) dr/dv: % change of r for 1 % in v
    elasticity_mass: float
    elasticity_stiffness: float

    @property
    def sensitive(self) -> bool:
        return not self.amplification < SENSITIVE

    def to_dict(self) -> dict:
        return dict(asdict(self), sensitive=self.sensitive, threshold=SENSITIVE)

    def describe(self) -> str:
        verdict = (f"SENSITIVE (amplification {self.amplification:.1f} >= {SENSITIVE:g})" if self.sensitive
                   else f"well conditioned (amplification {self.amplification:.2f})")
        return (f"radius {verdict}: 1 % in the snow stiffness moves r by {self.elasticity_stiffness:+.2f} %, "
                f"1 % in the speed by {self.elasticity_speed:+.2f} %, 1 % in the mass by "
                f"{self.elasticity_mass:+.2f} %")


def conditioning(solver, turn, step: float = 1e-3) -> Conditioning:
    """The conditioning of ``turn``, solved by ``solver`` (a CarvedTurnSolver) on its current mesh."""
    c, r0 = turn.conditions, turn.load_radius if turn.load_radius is not None else turn.radius
    r_model = turn.radius                       # = r_model(r0), the fixed point's own evaluation
    slope = (solver.model_radius(c, r0 * (1 + step))[0] - r_model) / (r0 * step)
    A = 1.0 / (1.0 - slope)
    # forward differences; backward at the upper end of the declared range (a turn at m = 500 kg)
    hv = step if SPEED.check(c.speed * (1 + step)) is None else -step
    hm = step if MASS.check(c.mass * (1 + step)) is None else -step
    dv = (solver.model_radius(replace(c, speed=c.speed * (1 + hv)), r0)[0] - r_model) / (c.speed * hv)
    dm = (solver.model_radius(replace(c, mass=c.mass * (1 + hm)), r0)[0] - r_model) / (c.mass * hm)
    sol = solver.static_with_stiffer_snow(turn.Fz, turn.edge_angle, 1 + step)
    k = getattr(solver.snow, "k", 1.0)
    dk = (float(sol.running.turn_radius().radius) - r_model) / (k * step)
    r = turn.radius
    return Conditioning(slope, A, A * dv, A * dm, A * dk, A * dv * c.speed / r, A * dm * c.mass / r,
                        A * dk * k / r)
