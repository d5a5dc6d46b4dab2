"""fmu_wrappers/turn.py: the coupled skier + stand-in ski (two FMUs through the master)."""
import math

import numpy as np
import pytest

from fmu_wrappers.mass_spring import PRESETS
from fmu_wrappers.turn import run_turn, ski_contract_start, turn_connections

STOP = 0.2
TRANSIENT = dict(start_in_equilibrium=False, slope_angle=math.radians(20.0), max_internal_step=1.25e-4)


def test_flat_steady_turn_stays_in_the_closed_form_equilibrium(fmus):
    m, v, r = 80.0, 11.0, 18.0
    run = run_turn(fmus["skier"], fmus["mass_spring"], stop_time=0.3, step=1e-3, speed=v, turn_radius=r,
                   skier_parameters=dict(mass=m))
    res = run.result
    R = m * math.hypot(v ** 2 / r, 9.81)                  # seed Eq. 4.3 on the flat (alpha = 0)
    k_snow = PRESETS["rigid_ski_on_snow"]["stiffness"]
    assert run.interface == "stand-in"
    assert np.max(np.abs(res["skier.binding_force"] - R)) < 1e-9 * R
    assert np.max(np.abs(res["ski.position"] - R / k_snow)) < 1e-9 * R / k_snow
    assert np.max(np.abs(res["skier.lean_angle"] - math.atan2(v ** 2 / r, 9.81))) < 1e-12


def test_the_coupled_run_converges_at_first_order(fmus):
    def force(step, extrapolation, iterations=0):
        res = run_turn(fmus["skier"], fmus["mass_spring"], stop_time=STOP, step=step,
                       extrapolation=extrapolation, iterations=iterations, skier_parameters=TRANSIENT,
                       ski_parameters=dict(max_internal_step=1.25e-4)).result
        return np.interp(np.linspace(0.0, STOP, 41), res.time, res["skier.binding_force"])

    reference = force(1.25e-4, "linear", iterations=2)
    steps = np.array([1e-3, 5e-4, 2.5e-4])
    errors = np.array([np.max(np.abs(force(h, "constant") - reference)) for h in steps])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(orders - 1.0) < 0.15), (errors, orders)
    assert errors[-1] < 1e-3 * np.max(np.abs(reference))


def test_connections_need_a_ski_interface(fmus):
    with pytest.raises(ValueError, match="offers neither the ski contract"):
        turn_connections(fmus["skier"])
    conns, kind = turn_connections(fmus["mass_spring"])
    assert kind == "stand-in" and [c.label for c in conns][0] == "skier.binding_force -> ski.force"
    with pytest.raises(ValueError, match="speed and turn radius must be > 0"):
        run_turn(fmus["skier"], fmus["mass_spring"], speed=0.0)


SKI = dict(elements=6, max_internal_step=2.5e-4, snow_law="elastic")
SHORT = 0.04


def test_the_turn_with_the_flexible_ski_fmu_converges_at_first_order(fmus):
    """skier + the real ski FMU (SkisnowSki, elastic snow): the ski contract (the binding loads to the
    ski), started in the skier's equilibrium; constant extrapolation (first order); Gauss-Seidel is
    unstable here at H = 2 ms (the leg in the ski is not: the next test).
    (With hypoplastic snow the error falls more slowly than H between 1 and 0.25 ms: docs/fmu.md.)"""
    def force(step, extrapolation="constant"):
        run = run_turn(fmus["skier"], fmus["ski"], stop_time=SHORT, step=step, extrapolation=extrapolation,
                       ski_parameters=SKI, leg="skier",
                       skier_parameters=dict(slope_angle=math.radians(20.0), max_internal_step=2.5e-4))
        assert run.interface == "ski contract"
        res = run.result
        return np.interp(np.linspace(0.0, SHORT, 33), res.time, res["skier.binding_force"]), res

    reference, res = force(2.5e-4, "linear")
    # the ski is settled under the skier's start load (Eq. 4.3 at the skier's start radius) and the
    # skier starts on the binding where that puts it: the leg carries exactly that load at t = 0
    start = ski_contract_start(fmus["ski"], dict(slope_angle=math.radians(20.0), speed=10.0, turn_radius=15.0))
    assert reference[0] == pytest.approx(start["initial_normal_force"], rel=1e-6)
    assert 5.0 < res["ski.turn_radius"][-1] < 20.0
    errors = np.array([np.max(np.abs(force(h)[0] - reference)) for h in (1e-3, 5e-4)])
    order = math.log2(errors[0] / errors[1])
    assert order > 0.7, (errors, order)
    assert errors[-1] < 0.02 * np.max(np.abs(reference))


LEG_STOP = 0.1
LEG_SKIER = dict(slope_angle=math.radians(20.0), angulation=0.1, max_internal_step=2.5e-4)


def leg_turn(fmus, step, leg, extrapolation="constant"):
    run = run_turn(fmus["skier"], fmus["ski"], stop_time=LEG_STOP, step=step, extrapolation=extrapolation,
                   ski_parameters=SKI, skier_parameters=LEG_SKIER, leg=leg)
    assert not run.result.rejected
    return run


@pytest.fixture(scope="module")
def leg_references(fmus):
    t = np.linspace(0.0, LEG_STOP, 41)
    return t, {leg: leg_turn(fmus, 2.5e-4, leg, "linear") for leg in ("skier", "ski")}


def test_the_leg_in_the_ski_is_the_same_turn_as_the_binding_loads(fmus, leg_references):
    """Two couplings of one continuous problem: the leg evaluated by the skier (its output F, split
    by the skier into F cos(gamma), F sin(gamma)) and by the ski (LegSpring, its own split) must agree
    as H -> 0.  At 2.5e-4 s with linear extrapolation each is at least 4x closer than the 2 % the
    constant extrapolation reaches at 5e-4 s (the test above): within 0.5 % of the load."""
    t, runs = leg_references
    assert runs["ski"].interface == "leg in the ski" and runs["skier"].interface == "ski contract"
    F = {leg: np.interp(t, r.result.time, r.result["skier.binding_force"]) for leg, r in runs.items()}
    start = ski_contract_start(fmus["ski"], dict(LEG_SKIER, speed=10.0, turn_radius=15.0))
    load = start["initial_normal_force"] / math.cos(LEG_SKIER["angulation"])
    assert F["ski"][0] == pytest.approx(load, rel=1e-6)       # the leg carries the start load at t = 0
    assert np.max(np.abs(F["ski"] - F["skier"])) < 5e-3 * np.max(np.abs(F["skier"]))


def test_the_leg_in_the_ski_converges_at_communication_steps_of_5_ms(fmus, leg_references):
    """Constant extrapolation: first order; stable at H = 5 ms (c H / m = 0.1 on the 75 kg body,
    where the binding-load coupling has c H / m = 1.9 on the ski's 4 kg and fails): its error is no
    larger than first order predicts from the two finer steps (4x the error at 1.25 ms)."""
    t, runs = leg_references
    reference = np.interp(t, runs["ski"].result.time, runs["ski"].result["skier.binding_force"])
    steps = (5e-3, 2.5e-3, 1.25e-3)
    errors = []
    for h in steps:
        res = leg_turn(fmus, h, "ski").result
        errors.append(np.max(np.abs(np.interp(t, res.time, res["skier.binding_force"]) - reference)))
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0), errors
    assert abs(math.log2(errors[1] / errors[2]) - 1.0) < 0.25, errors
    assert errors[0] <= 4 * errors[2], errors
