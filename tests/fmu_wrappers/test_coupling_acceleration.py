"""IQN-ILS (fmu_wrappers/coupling_acceleration.py): on linear fixed-point maps against numpy's solve, and
in the master on a stiff split oscillator where plain Gauss-Seidel iteration fails, against the closed form."""
import numpy as np
import pytest

from fmu_wrappers.convergence import coupling_error, two_mass_cosimulation
from fmu_wrappers.coupling_acceleration import InterfaceQuasiNewton
from fmu_wrappers.master import CoSimulation, MasterError


def iterate(A, b, x0, sweeps, accelerate):
    qn = InterfaceQuasiNewton(np.ones_like(x0)) if accelerate else None
    x = x0
    for _ in range(sweeps):
        x_tilde = A @ x + b
        x = qn.next(x, x_tilde) if qn else x_tilde
    return x


@pytest.mark.parametrize("m", [1, 3, 5])
def test_on_a_linear_map_it_is_exact_after_m_plus_one_sweeps_where_plain_iteration_diverges(m):
    rng = np.random.default_rng(m)
    Q, _ = np.linalg.qr(rng.normal(size=(m, m)))
    A = Q @ np.diag(-np.linspace(1.5, 4.0, m)) @ Q.T          # spectral radius 4: plain iteration diverges
    b = rng.normal(size=m)
    exact = np.linalg.solve(np.eye(m) - A, b)
    x0 = np.zeros(m)
    plain = iterate(A, b, x0, m + 2, accelerate=False)
    assert np.linalg.norm(plain - exact) > 2 * np.linalg.norm(x0 - exact)        # 1.5^3 at least
    accelerated = iterate(A, b, x0, m + 2, accelerate=True)
    assert np.linalg.norm(accelerated - exact) < 1e-9 * np.linalg.norm(exact)


def test_scaling_makes_values_of_different_units_weigh_alike():
    # the same map in metres and in micrometres for the second value: the same iterates
    A = np.array([[-2.0, 0.5], [0.3, -3.0]])
    b = np.array([1.0, 2.0])
    S = np.diag([1.0, 1e6])
    As, bs = S @ A @ np.linalg.inv(S), S @ b
    qn, qs = InterfaceQuasiNewton(np.array([1.0, 1.0])), InterfaceQuasiNewton(np.array([1.0, 1e6]))
    x, xs = np.zeros(2), np.zeros(2)
    for _ in range(2):
        x, xs = qn.next(x, A @ x + b), qs.next(xs, As @ xs + bs)
    assert np.allclose(S @ x, xs, rtol=1e-12)


# A light mass a (the ski) driven through a stiff spring-damper by a heavy mass b (the skier), b stepping
# first with a's motion extrapolated: the skier-ski coupling of `skisnow cosim` in two masses.  The light
# mass starts where its springs balance (the fast mode, 330 rad/s, damped by c1, hardly excited).
STIFF = dict(m1=0.01, m2=1.0, k1=100.0, k2=1.0e3, c1=2.0, c2=2.0, x1=0.1 * 1e3 / 1.1e3, x2=0.1)


def run(fmus, step, iterations, acceleration):
    split, p = two_mass_cosimulation(fmus["mass_spring"], STIFF)
    sim = CoSimulation(list(split.slaves.values()), split.connections, order=["b", "a"])
    result = sim.run(0.5, step=step, extrapolation="linear", iterations=iterations, acceleration=acceleration,
                     retry_on_discard=False)
    return result, p


def test_in_the_master_a_stiff_split_converges_at_a_step_where_gauss_seidel_fails(fmus):
    # the sweep's gain c2 H / m1 = 2 and k2 H^2 / (2 m1) = 5 at H = 10 ms: Gauss-Seidel iteration diverges
    try:
        plain, p = run(fmus, 0.01, 6, "none")
        plain_error = coupling_error(plain, p)
    except MasterError:
        plain_error = np.inf
    assert plain_error > 1.0                     # metres, from a start of 0.1 m: it blew up
    errors = {}
    for h in (0.01, 0.005):
        result, p = run(fmus, h, 6, "iqn-ils")
        assert result.iteration_converged.mean() > 0.9
        errors[h] = coupling_error(result, p)
    assert errors[0.01] < 0.1 * STIFF["x2"]
    order = np.log(errors[0.01] / errors[0.005]) / np.log(2.0)
    assert order > 1.5, errors                   # the converged iteration keeps linear extrapolation's order 2


def test_unknown_acceleration_is_an_error(fmus):
    sim, _ = two_mass_cosimulation(fmus["mass_spring"])
    with pytest.raises(ValueError, match="acceleration must be one of"):
        sim.run(0.01, step=1e-3, acceleration="aitken")


def test_the_command_line_offers_the_masters_accelerations():
    from fmu_wrappers.coupling_acceleration import ACCELERATIONS
    from skisnow.cli import build_parser

    parser = build_parser()
    cosim = next(a for a in parser._subparsers._group_actions[0].choices["cosim"]._actions
                 if a.dest == "acceleration")
    assert tuple(cosim.choices) == ACCELERATIONS
