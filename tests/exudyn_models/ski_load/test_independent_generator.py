"""The independent ski_load generator (exudyn_models/ski_load/independent.py): numpy/scipy only, and
right where a closed form exists (Hetényi's beam on an elastic foundation)."""
import json
import subprocess
import sys

import numpy as np
import pytest

from analysis.cases import load_case
from analysis.diagnosis.benchmark_noise import MISDECLARED
from exudyn_models.ski_load import independent as I


def test_the_generator_imports_no_model_code():
    code = ("import json, sys; import exudyn_models.ski_load.independent as m; "
            "print(json.dumps(sorted(k for k in sys.modules if k.startswith(('exudyn', 'analysis')))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    mods = json.loads(out)
    assert "exudyn_models.ski_load.independent" in mods
    model_code = [m for m in mods if m == "exudyn" or m.startswith("exudyn.")
                  or (m.startswith("exudyn_models.") and m not in ("exudyn_models.ski_load",
                                                                  "exudyn_models.ski_load.independent"))]
    assert model_code == []


def hetenyi(x, *, q, a, k_f, beta):
    """Deflection (down) of an infinite uniform beam on a Winkler foundation of modulus k_f [N/m^2]
    under the line load q [N/m] over |x| <= a (Hetényi 1946, Art. 10: the point-load solution
    P beta / (2 k_f) A(beta |x|) integrated; D(z) = exp(-z) cos z)."""
    D = lambda z: np.exp(-z) * np.cos(z)  # noqa: E731
    x = np.abs(x)
    inside = q / (2 * k_f) * (2.0 - D(beta * (a - x)) - D(beta * (a + x)))
    outside = q / (2 * k_f) * (D(beta * (x - a)) - D(beta * (x + a)))
    return np.where(x <= a, inside, outside)


def test_hetenyi_uniform_beam_on_a_linear_foundation():
    """A 4 m uniform beam (EI 100 N m^2, flat, 7 cm wide) on p = k e: beta L = 26, so the ends do not
    matter (exp(-beta L / 2) ~ 2e-6); the dead load (20 kg/m) keeps the whole beam in contact, and
    sinks it uniformly by rho g / k_f.  The finite differences match the closed form to 1 % of the
    peak on 241 nodes and come closer on 481 (second order)."""
    n = 41
    table = {"x": np.linspace(-2.0, 2.0, n), "half_width": np.full(n, 0.035), "camber": np.zeros(n),
             "EI": np.full(n, 100.0), "line_density": np.full(n, 20.0)}
    k, Fz, EI = 1.0e7, 500.0, 100.0
    k_f = k * 2 * 0.035
    beta = (k_f / (4 * EI)) ** 0.25
    x = np.linspace(-1.0, 1.0, 41)
    exact = 20.0 * I.G / k_f + hetenyi(x, q=Fz / (2 * I.BOOT_HALF), a=I.BOOT_HALF, k_f=k_f, beta=beta)
    err = {}
    for nodes in (241, 481):
        (e,) = I.solve_cycle(table, [Fz], k=k, stations=x, nodes=nodes)
        err[nodes] = float(np.max(np.abs(e - exact)))
    assert err[241] < 0.01 * exact.max()
    assert err[481] < 0.5 * err[241]


def test_curved_unloading_keeps_the_permanent_set_and_tends_to_elastic_snow():
    """After 900 N and back to 300 N the ski under the binding rests on the compacted snow between the
    permanent set e_max (1 - 1/r) and e_max, deeper than on elastic snow at 300 N; at r -> 1 the law
    tends to p = k e (no memory: the null of the effect)."""
    table, x = I.ski_table(), np.array([0.0])
    e900, e300 = I.solve_cycle(table, [900.0, 300.0], k=1e7, effects={"hypoplastic_snow": 4.0}, stations=x)
    (elastic300,) = I.solve_cycle(table, [300.0], k=1e7, stations=x)
    assert e900[0] * (1 - 1 / 4.0) < e300[0] < e900[0]
    assert e300[0] > elastic300[0]
    a = I.noise_free(I.Design(), {"hypoplastic_snow": 1.0 + 1e-4})
    b = I.noise_free(I.Design())
    assert np.max(np.abs(a - b)) < 1e-3 * np.max(np.abs(b))


def test_effects_change_the_data_where_they_should(tmp_path):
    """binding_stiffening acts under the binding only (the profile changes most within 0.4 m of it);
    a case folder of each noise kind reads back, the misdeclared one with twice the declared noise."""
    d = I.Design()
    x = I.station_x(I.ski_table(), d.stations)
    diff = np.abs(I.noise_free(d, {"binding_stiffening": 2.0}) - I.noise_free(d)).reshape(len(d.loads), -1)
    assert np.all(np.abs(x[np.argmax(diff, axis=1)]) < 0.4)
    for kind in ("white", "misdeclared"):
        folder, _, _, clean = I.write_case(tmp_path / kind, design=d, sigma=5e-5, noise_kind=kind, seed=2)
        case = load_case(folder)
        e = np.asarray(case.table("penetration")["e"], dtype=float)
        rms = float(np.sqrt(np.mean((e - clean) ** 2)))
        want = 5e-5 * (MISDECLARED if kind == "misdeclared" else 1.0)
        assert 0.7 * want < rms < 1.3 * want
        assert case.noise["sigma_e"] == pytest.approx(5e-5)


@pytest.mark.parametrize("effect, value", [(None, 0.0), ("hypoplastic_snow", 4.0)])
def test_the_two_generators_agree_where_their_laws_agree(effect, value):
    """The 64-element Exudyn ski of synthetic.py and the beam on the same truth (preset ski A, flat, the
    cycle 200 .. 950 .. 200 N): within a quarter of the independent study's 0.02 mm noise, also through the
    unloading steps when the beam's branch is the library's straight one (exponent m = 1)."""
    from exudyn_models.ski import COLUMNS
    from exudyn_models.ski_load.synthetic import DESIGNS, design_stations, true_penetration

    design = DESIGNS["cycle_flat"]
    ski, steps, pen = true_penetration(effect, value, design)
    table = {c: np.asarray(getattr(ski, c), dtype=float) for c in COLUMNS}
    fd = I.solve_cycle(table, design.loads, k=design.k, effects={effect: value} if effect else {},
                       stations=design_stations(ski, design), exponent=1.0)
    d = np.concatenate([pen[s.load][1] - e for s, e in zip(steps, fd)])
    assert float(np.sqrt(np.mean(d ** 2))) < 0.25 * 2e-5


def test_the_independent_points_cover_every_cell():
    """Every effect of the generator at 3 and 10 x the noise under each noise kind; the null cases' noise
    kinds take turns (a study cut short stays balanced)."""
    from analysis.diagnosis.benchmark_noise import NOISE_KINDS
    from exudyn_models.ski_load.benchmark_cases import independent_null_points, independent_points

    pts = independent_points(per_cell=2)
    cells = {(p["effect"], p["strength"], p["noise_kind"]) for p in pts}
    assert len(pts) == 2 * len(cells) == 2 * len(I.LIBRARY + I.OUTSIDE) * 2 * len(NOISE_KINDS)
    assert len({p["seed"] for p in pts}) == len(pts)
    null = independent_null_points(per_kind=3)
    assert [p["noise_kind"] for p in null[:4]] == list(NOISE_KINDS) and len(null) == 12
