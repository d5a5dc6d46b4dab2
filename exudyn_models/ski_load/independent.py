"""An independent ski_load generator: a finite-difference beam on hypoplastic snow.

Written from the thesis's equations alone, without the project's ski, beam, snow or case
code (numpy only, the case files written by hand in the format of docs/cases.md):

- the ski is an Euler-Bernoulli beam (Sec. 5.2), (EI w'')'' = f, lying flat (edge angle 0) on
  the snow; its unloaded running surface is camber(x) above a flat surface, w(x) is its
  vertical displacement (up), and the penetration e = -(camber + w) (Eq. 5.7 at edge 0);
- loads: the skier's Fz as the line load Fz / (2a) over the boot region |x| <= a = 0.15 m,
  the dead load line_density g (Sec. 5.2), the snow's line load 2 half_width p(e) upwards;
- free ends: the discrete energy 1/2 sum EI_i h (w_{i+1} - 2 w_i + w_{i-1})^2 / h^4 over the
  interior nodes has the free-free beam's natural boundary conditions (no moment, no shear);
  equilibrium K w = F(w) is solved by Newton's method on 241 nodes;
- snow (Eq. 5.6 and abstract 6.7): first loading p = k e; the snow keeps its deformation.
  Unloading from the deepest penetration e_max (pressure p_max = k e_max) follows a *curved*
  branch down to the permanent set e_p = e_max (1 - 1/ratio):
  p = p_max ((e - e_p) / (e_max - e_p))^m, m = 1.5, the power law of unloading curves in
  indentation tests (Oliver and Pharr 1992: m = 1.2 to 1.5).  The library's hypoplastic law
  unloads on a straight line instead (exudyn_models/snow/hypoplastic.py): the two agree on the
  permanent set for a linear branch of stiffness ratio k but differ in shape.  Reloading
  follows the same curve back to e_max, then the virgin line.  Every node keeps its own e_max.
"""
from __future__ import annotations

import math

import numpy as np

G = 9.806
BOOT_HALF = 0.15      # m (Sec. 5.2)
NODES = 241
UNLOADING_EXPONENT = 1.5


def ski_table(n: int = 35) -> dict[str, np.ndarray]:
    """A plain analytic ski (x from tail to shovel, binding at x = 0), SI units."""
    x = np.linspace(-0.75, 0.95, n)
    u = (x - 0.1) / 0.85
    return {"x": x, "half_width": 0.034 + 0.014 * u ** 2, "thickness": 0.02 - 0.01 * u ** 2,
            "camber": 0.004 * (1.0 - u ** 2), "EI": 30.0 + 700.0 * np.exp(-((x - 0.05) / 0.35) ** 2),
            "GJ": 40.0 + 800.0 * np.exp(-((x - 0.05) / 0.35) ** 2), "line_density": np.full(n, 2.2)}


class Snow:
    """Per-node memory of the curved-unloading law of the module docstring."""

    def __init__(self, n: int, k: float, ratio: float):
        self.k, self.ratio = float(k), float(ratio)
        self.e_max = np.zeros(n)

    def pressure(self, e):
        k, m = self.k, UNLOADING_EXPONENT
        emax = self.e_max
        p_max = k * emax
        e_p = emax * (1.0 - 1.0 / self.ratio)
        span = np.maximum(emax - e_p, 1e-15)
        virgin = e >= emax
        s = np.clip((e - e_p) / span, 0.0, None)
        p_u, dp_u = p_max * s ** m, p_max * m * s ** (m - 1) / span
        p = np.where(virgin, k * np.maximum(e, 0.0), p_u)
        dp = np.where(virgin, np.where(e > 0, k, 0.0), dp_u)
        return p, dp

    def commit(self, e):
        self.e_max = np.maximum(self.e_max, e)


def solve_cycle(table: dict, loads, *, k: float, ratio: float, stations: np.ndarray, nodes: int = NODES):
    """Penetration e [m] at ``stations`` after each load Fz [N] in ``loads`` (in order, memory kept)."""
    xs = np.asarray(table["x"], dtype=float)
    x = np.linspace(xs[0], xs[-1], nodes)
    h = x[1] - x[0]
    EI = np.interp(x, xs, table["EI"])
    hw = np.interp(x, xs, table["half_width"])
    camber = np.interp(x, xs, table["camber"])
    rho = np.interp(x, xs, table["line_density"])
    weight = np.full(nodes, h)
    weight[[0, -1]] = 0.5 * h
    D2 = np.zeros((nodes - 2, nodes))
    for i in range(nodes - 2):
        D2[i, i:i + 3] = (1.0, -2.0, 1.0)
    D2 /= h * h
    K = D2.T @ (EI[1:-1, None] * h * D2)
    snow = Snow(nodes, k, ratio)
    boot = np.abs(x) <= BOOT_HALF + 1e-12
    w = -camber.copy()                       # first guess: the ski pressed flat onto the surface
    out = []
    for Fz in loads:
        f_ext = -(weight * rho * G)
        f_ext[boot] -= weight[boot] * Fz / (2.0 * BOOT_HALF) * (2 * BOOT_HALF) / weight[boot].sum()
        for it in range(200):
            e = -(camber + w)
            p, dp = snow.pressure(e)
            c = 2.0 * hw * weight
            R = K @ w - f_ext - c * p
            Jm = K + np.diag(c * dp) + 1e-9 * np.eye(nodes) * float(np.max(c) * k)
            dw = -np.linalg.solve(Jm, R)
            step = 1.0
            r0 = float(R @ R)
            while step > 1e-4:          # backtracking: contact edges make Newton overshoot
                wt = w + step * dw
                pt, _ = snow.pressure(-(camber + wt))
                Rt = K @ wt - f_ext - c * pt
                if float(Rt @ Rt) < r0 or step < 2e-4:
                    break
                step *= 0.5
            w = wt
            if np.max(np.abs(step * dw)) < 1e-12:
                break
        else:
            raise RuntimeError(f"the beam on snow did not converge at Fz = {Fz} N")
        force = float(np.sum(c * snow.pressure(-(camber + w))[0]))
        total = Fz + float(np.sum(weight * rho * G))
        if abs(force - total) > 1e-6 * total:
            raise RuntimeError(f"equilibrium not met at Fz = {Fz} N: snow {force:.6g} N, load {total:.6g} N")
        e = -(camber + w)
        snow.commit(e)
        out.append(np.interp(stations, x, e))
    return out


def write_case(folder, *, loads=(300.0, 900.0, 450.0, 150.0), k=1.0e7, ratio=4.0, stations=10,
               sigma=5e-5, seed=0, noise_sigma=None, stiffness=1.0):
    """A ski_load case folder (docs/cases.md): the loading-unloading cycle ``loads`` [N] of the ski on
    the curved-unloading snow, penetration at ``stations`` points per step with white noise ``sigma``
    (declared in case.toml as ``noise_sigma``, default ``sigma``).  ``stiffness``: the real ski's EI is
    this factor times the table's (the table written is the nominal one)."""
    from pathlib import Path

    folder = Path(folder)
    folder.mkdir(parents=True)
    table = ski_table()
    x = np.linspace(table["x"][0] + 0.12, table["x"][-1] - 0.12, stations)
    real = dict(table, EI=stiffness * table["EI"])
    profiles = solve_cycle(real, loads, k=k, ratio=ratio, stations=x)
    rng = np.random.default_rng(seed)
    cols = ("x", "half_width", "thickness", "camber", "EI", "GJ", "line_density")
    rows = zip(*(table[c] for c in cols))
    (folder / "ski.csv").write_text(",".join(cols) + "\n" + "".join(",".join(f"{v:.9g}" for v in r) + "\n"
                                                                      for r in rows))
    (folder / "loads.csv").write_text("load,Fz,Mx,My\n" + "".join(f"{i + 1},{F:.6g},0,0\n"
                                                                  for i, F in enumerate(loads)))
    lines = []
    for i, e in enumerate(profiles):
        e = e + sigma * rng.standard_normal(e.size)
        lines += [f"{i + 1},{a:.6f},{b:.9e}\n" for a, b in zip(x, e)]
    (folder / "penetration.csv").write_text("load,x,e\n" + "".join(lines))
    (folder / "case.toml").write_text(
        'experiment = "ski_load"\ntitle = "beam on snow with curved unloading (independent generator)"\n'
        '[known]\nedge_deg = 0.0\n[data]\nski = "ski.csv"\nloads = "loads.csv"\npenetration = "penetration.csv"\n'
        f'[noise]\nsigma_e = {noise_sigma or sigma}\n')
    return folder, profiles, x
