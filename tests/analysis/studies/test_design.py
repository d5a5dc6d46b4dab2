"""Designs: sizes, order, stratification, value mapping and determinism from the seed."""

import numpy as np
import pytest

import analysis.studies.testing  # noqa: F401
from analysis.studies import design_points, design_size, parse_spec, spawn_seeds
from analysis.studies.design import design_values, unit_sample

STANDIN = "analysis.studies.testing:SKIING_EQUATION_STANDIN"


def make(design, parameters, **sweep):
    return parse_spec({"sweep": {"model": STANDIN, "design": design, **sweep}, "parameters": parameters})


def test_grid_is_the_product_with_the_first_axis_slowest_and_ends_included():
    spec = make("grid", {"speed": {"range": [8.0, 12.0], "steps": 3}, "ski": ["A", "B"]})
    values = design_values(spec)
    assert [(v["speed"], v["ski"]) for v in values] == [
        (8.0, "A"), (8.0, "B"), (10.0, "A"), (10.0, "B"), (12.0, "A"), (12.0, "B")]
    assert design_size(spec) == 6


def test_grid_log_scale_is_geometric():
    spec = make("grid", {"speed": {"range": [1.0, 16.0], "steps": 5, "scale": "log"}})
    assert [v["speed"] for v in design_values(spec)] == pytest.approx([1.0, 2.0, 4.0, 8.0, 16.0], rel=1e-12)


def test_latin_hypercube_hits_every_stratum_of_every_axis_once():
    n = 16
    spec = make("lhs", {"speed": {"range": [8.0, 12.0]}, "slope_deg": {"range": [10.0, 30.0]}},
                samples=n, seed=3)
    values = design_values(spec)
    for name, (lo, hi) in (("speed", (8.0, 12.0)), ("slope_deg", (10.0, 30.0))):
        strata = sorted(int((v[name] - lo) / (hi - lo) * n) for v in values)
        assert strata == list(range(n))


def test_random_designs_are_pure_functions_of_the_seed():
    params = {"speed": {"range": [8.0, 12.0]}, "traverse_deg": {"range": [45.0, 135.0]}}
    for design in ("lhs", "sobol"):
        a = design_values(make(design, params, samples=8, seed=1))
        b = design_values(make(design, params, samples=8, seed=1))
        c = design_values(make(design, params, samples=8, seed=2))
        assert a == b and a != c


def test_sobol_points_are_balanced_in_each_axis():
    # a scrambled Sobol' sequence of 2^m points puts exactly one point into each of the 2^m
    # equal intervals of every axis (its (0, m, d)-net property in one dimension)
    spec = make("sobol", {"speed": {"range": [0.0, 32.0]}, "slope_deg": {"range": [0.0, 32.0]}},
                samples=32, seed=5)
    u = unit_sample(spec)
    for axis in range(2):
        assert sorted((u[:, axis] * 32).astype(int)) == list(range(32))


def test_saltelli_size_and_order_follow_salib():
    params = {"speed": {"range": [8.0, 12.0]}, "slope_deg": {"range": [10.0, 30.0]},
              "traverse_deg": {"range": [45.0, 135.0]}}
    first = make("saltelli", params, samples=8, seed=1)
    second = make("saltelli", params, samples=8, seed=1, second_order=True)
    assert len(design_values(first)) == design_size(first) == 8 * (3 + 2)
    assert len(design_values(second)) == design_size(second) == 8 * (2 * 3 + 2)
    u = unit_sample(first)
    # Saltelli's blocks: A, then A with column j from B (j = 1..D), then B
    a, ab1, b = u[0], u[1], u[4]
    assert ab1[0] == b[0] and ab1[1] == a[1] and ab1[2] == a[2]


def test_value_lists_and_int_ranges_map_the_unit_interval_evenly():
    spec = make("lhs", {"ski": ["A", "B"], "speed": {"range": [8.0, 12.0]}}, samples=10, seed=0)
    skis = [v["ski"] for v in design_values(spec)]
    assert skis.count("A") == skis.count("B") == 5  # LHS strata: 5 below u = 0.5, 5 above


def test_points_carry_defaults_fixed_and_swept_values():
    spec = parse_spec({"sweep": {"model": STANDIN, "design": "grid"},
                       "parameters": {"speed": {"range": [8.0, 10.0], "steps": 2}},
                       "fixed": {"mass": 70.0}})
    points = design_points(spec)
    assert [p["speed"] for p in points] == [8.0, 10.0]
    assert all(p["mass"] == 70.0 and p["slope_deg"] == 20.0 and p["ski"] == "A" for p in points)
    assert set(points[0]) == set(spec.model.parameter_names)


def test_spawn_seeds_are_deterministic_and_distinct():
    a, b = spawn_seeds(42, 100), spawn_seeds(42, 100)
    assert a == b and len(set(a)) == 100 and spawn_seeds(43, 100) != a
    # replicate k gets the same stream whatever the total number of replicates
    assert spawn_seeds(42, 10) == a[:10]
    assert np.random.default_rng(a[3]).random() == np.random.default_rng(spawn_seeds(42, 5)[3]).random()
    assert all(0 <= s < 2 ** 32 for s in a)
