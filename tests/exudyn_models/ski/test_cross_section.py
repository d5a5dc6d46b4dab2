"""Layered cross-section (seed Sec. 5.2) against closed forms and finite volumes.

References: EI = E b h^3 / 12; Saint-Venant's series for the torsion constant of a
rectangle and Timoshenko's tabulated coefficients k in J = k b h^3 (Theory of
Elasticity, Sec. 109: b/h = 1: 0.141, 2: 0.229, 3: 0.263, 4: 0.281, 5: 0.291,
10: 0.312); a two-layer section by hand; finite-volume solves (fd_torsion.py) of
Delta Phi = 1 with the seed's GJ formula, and of the exact composite torsion
problem div(G^-1 grad Psi) = -2.
"""
import math

import numpy as np
import pytest

from exudyn_models.ski.cross_section import MATERIALS, Layer, Material, section, section_properties
from fd_torsion import composite_gj, graded, poisson_seed_gj

WOOD = Material("wood", E=10e9, G=0.7e9, density=550.0)
STEEL = Material("steel", E=210e9, G=81e9, density=7850.0)


def saint_venant_J(b, h, terms=200):
    n = np.arange(terms)
    return b * h ** 3 / 3 * (1 - 192 * h / (math.pi ** 5 * b) * np.sum(np.tanh((2 * n + 1) * math.pi * b / (2 * h)) / (2 * n + 1) ** 5))


@pytest.mark.parametrize("b, h", [(0.07, 0.015), (0.02, 0.02), (0.1, 0.004)])
def test_homogeneous_rectangle(b, h):
    s = section([Layer(WOOD, h)], b / 2)
    assert s.neutral_axis == pytest.approx(h / 2, rel=1e-14)
    assert s.EI == pytest.approx(WOOD.E * b * h ** 3 / 12, rel=1e-13)
    assert s.EA == pytest.approx(WOOD.E * b * h, rel=1e-14)
    assert s.mass_per_length == pytest.approx(WOOD.density * b * h, rel=1e-14)
    assert s.GJ == pytest.approx(WOOD.G * saint_venant_J(b, h), rel=1e-6)


@pytest.mark.parametrize("ratio, k", [(1, 0.141), (2, 0.229), (3, 0.263), (4, 0.281), (5, 0.291), (10, 0.312)])
def test_timoshenkos_table(ratio, k):
    h = 0.01
    s = section([Layer(WOOD, h)], ratio * h / 2)
    assert s.GJ / (WOOD.G * ratio * h * h ** 3) == pytest.approx(k, abs=0.0005)


def test_series_converges_fast():
    layers = [Layer(WOOD, 0.012)]
    few, many = section(layers, 0.033, terms=3).GJ, section(layers, 0.033, terms=400).GJ
    assert few == pytest.approx(many, rel=1e-3)
    assert section(layers, 0.033).GJ == pytest.approx(many, rel=1e-6)


def test_two_layers_by_hand():
    """1 mm steel under 9 mm wood, 70 mm wide (z from the running surface):
    EA = 210e9*0.07*0.001 + 10e9*0.07*0.009 = 14.7e6 + 6.3e6 = 21.0e6 N;
    z0 = (14.7e6*0.0005 + 6.3e6*0.0055) / 21.0e6 = 0.002 m;
    EI = 210e9*0.07*(0.001^3/12 + 0.001*0.0015^2) + 10e9*0.07*(0.009^3/12 + 0.009*0.0035^2)
       = 210e9*0.07*2.3333e-9 + 10e9*0.07*1.71e-7 = 34.3 + 119.7 = 154.0 N m^2."""
    s = section([Layer(STEEL, 0.001), Layer(WOOD, 0.009)], 0.035)
    assert s.EA == pytest.approx(21.0e6, rel=1e-12)
    assert s.neutral_axis == pytest.approx(0.002, rel=1e-12)
    assert s.EI == pytest.approx(34.3 + 119.7, rel=1e-12)
    assert s.mass_per_length == pytest.approx(0.07 * (0.001 * 7850 + 0.009 * 550), rel=1e-12)


def test_splitting_a_layer_or_filling_its_sides_with_itself_changes_nothing():
    one = section([Layer(WOOD, 0.012)], 0.033)
    split = section([Layer(WOOD, 0.004), Layer(WOOD, 0.008, WOOD, 0.005)], 0.033)
    for attr in ("EI", "GJ", "neutral_axis", "mass_per_length"):
        assert getattr(split, attr) == pytest.approx(getattr(one, attr), rel=1e-12)


def test_side_width_may_vary_along_x():
    """A sidewall whose width follows x: at each station the section equals the one
    with that constant width."""
    layers = [Layer(WOOD, 0.012, STEEL, lambda x: 0.002 + 0.002 * np.abs(np.asarray(x)))]
    props = section_properties(layers, [0.0, 1.0], [0.03, 0.03])
    for x, e in ((0.0, 0.002), (1.0, 0.004)):
        s = section([Layer(WOOD, 0.012, STEEL, e)], 0.03)
        i = int(x)
        assert props["EI"][i] == pytest.approx(s.EI) and props["GJ"][i] == pytest.approx(s.GJ)
    assert props["EI"][1] > props["EI"][0]


def test_torsion_function_solves_the_poisson_problem():
    s = section([Layer(WOOD, 0.012)], 0.033, terms=200)
    w, d, h = 0.033, 0.012, 1e-4
    y, z = np.meshgrid(np.linspace(-0.03, 0.03, 7), np.linspace(0.002, 0.010, 5))
    lap = (s.torsion_function(y + h, z) + s.torsion_function(y - h, z) + s.torsion_function(y, z + h)
           + s.torsion_function(y, z - h) - 4 * s.torsion_function(y, z)) / h ** 2
    assert lap == pytest.approx(np.ones_like(lap), abs=2e-3)
    edge = np.linspace(0, d, 9)
    assert np.abs(s.torsion_function(np.full(9, w), edge)).max() < 1e-7 * d ** 2
    assert np.abs(s.torsion_function(np.linspace(-w, w, 9), np.zeros(9))).max() < 1e-12


def _example_section(x=0.0, half_width=0.033):
    from exudyn_models.ski.presets import example_layers
    return section(example_layers(), half_width, x)


def _grid(s, refine):
    ys = sorted({p.y0 for p in s.pieces} | {p.y1 for p in s.pieces})
    zs = sorted({p.z0 for p in s.pieces} | {p.z1 for p in s.pieces})
    ny = [max(4, math.ceil((b - a) / 0.002 * refine)) for a, b in zip(ys[:-1], ys[1:])]
    nz = [max(2, math.ceil((b - a) / 0.0008 * refine)) for a, b in zip(zs[:-1], zs[1:])]
    return graded(np.array(ys), ny), graded(np.array(zs), nz)


def test_composite_gj_series_against_finite_volumes():
    """The seed's GJ formula with the series Phi vs with a finite-volume Phi, composite
    layup under the binding (7 layers, steel edges, ABS sidewalls; GJ = 345.2 N m^2): the
    difference falls with the grid (0.33 %, 0.20 %, 0.14 %, 0.042 % of GJ on 46x30 to
    263x179 cells; 0.012 % on 16x finer, not run here) and ends below 0.1 %."""
    s = _example_section()
    errors = []
    for refine in (1, 2, 4, 8):
        fy, fz = _grid(s, refine)
        errors.append(abs(poisson_seed_gj(fy, fz, s.pieces, s.neutral_axis) / s.GJ - 1))
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[3] < 1e-3


def test_homogeneous_exact_torsion_equals_the_series():
    s = section([Layer(WOOD, 0.012)], 0.033)
    fy, fz = _grid(s, 4)
    assert composite_gj(fy, fz, s.pieces) == pytest.approx(s.GJ, rel=1e-3)


def test_seeds_composite_formula_overestimates_gj():
    """Finding: for the example layup (stiff titanal skins around a soft core) the
    seed's formula -- the homogeneous Phi weighted by G -- gives GJ 19 % above the exact
    composite Saint-Venant value (345 vs 291 N m^2 under the binding, EI = 610 N m^2).
    The seed itself used GJ = 1.2 EI for its skis; this layup has GJ / EI = 0.57 (seed
    formula) or 0.48 (exact)."""
    s = _example_section()
    fy, fz = _grid(s, 4)
    exact = composite_gj(fy, fz, s.pieces)
    assert s.GJ / exact == pytest.approx(1.188, abs=0.005)
    assert s.GJ / s.EI == pytest.approx(0.566, abs=0.005)
    assert exact / s.EI == pytest.approx(0.476, abs=0.005)


def test_section_properties_along_the_ski():
    from exudyn_models.ski.presets import example_layers
    x = np.array([-0.8, 0.0, 0.8])
    props = section_properties(example_layers(), x, [0.05, 0.033, 0.055])
    assert props["thickness"][1] == pytest.approx(0.0015 + 0.0008 * 2 + 0.0005 * 2 + 0.013 + 0.0006, rel=1e-3)
    assert props["EI"][1] > props["EI"][0] and props["EI"][1] > props["EI"][2]
    for i in range(3):
        s = _example_section(x[i], [0.05, 0.033, 0.055][i])
        assert props["GJ"][i] == s.GJ and props["EI"][i] == s.EI


@pytest.mark.parametrize("call, words", [
    (lambda: section([], 0.03), "no layers"),
    (lambda: section([Layer(WOOD, -0.001)], 0.03), "layer 0 .'wood'.: thickness must be >= 0"),
    (lambda: section([Layer(WOOD, 0.01, STEEL, 0.04)], 0.03), "side_width 0.04 m leaves no inner part"),
    (lambda: section([Layer(WOOD, 0.0)], 0.03), "zero thickness"),
    (lambda: Layer(WOOD, 0.01, STEEL), "both side_material and side_width"),
    (lambda: Layer(WOOD, 0.01, None, 0.002), "side_width given without side_material"),
    (lambda: section([Layer(WOOD, 0.01, STEEL, lambda x: -0.001 + 0 * x)], 0.03), "side_width must be >= 0"),
    (lambda: Material("bad", E=-1.0, G=1.0, density=1.0), "E must be > 0"),
    (lambda: section([Layer(WOOD, 0.01)], 0.0), "half width"),
])
def test_bad_input(call, words):
    with pytest.raises(ValueError, match=words):
        call()


def test_materials_are_plausible():
    for m in MATERIALS.values():
        assert 0.1 < m.E / m.G < 15 and m.density > 500
