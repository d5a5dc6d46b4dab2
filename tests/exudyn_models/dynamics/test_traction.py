"""foundation/traction.py and the dynamic part of foundation/foundation.py.

References: Coulomb's law (friction = mu times the normal force, against the
sliding), central finite differences of the force (the analytic Jacobians),
the wall law written out by hand (elastic k_w delta up to p_ult, one-sided).
"""
import numpy as np
import pytest
from dynamics_cases import dense, driven

from exudyn_models.foundation import SideGuidance, WallState


def test_friction_is_mu_times_the_normal_force_against_the_sliding(settled_ski):
    # in the carving frame the snow passes under the ski at 10 m/s: the ski slides forward on it
    loads, _, _ = settled_ski.snow_loads(0.0)
    F = loads.surface.integral.F                                       # pressure line force [N/m]
    f, n, v = loads.friction.force, loads.surface.normal, loads.velocity
    inside = F > 0
    # Coulomb at every point: |f| = mu F (regularization: 1 - 5e-7 at 10 m/s), in the running
    # surface, against the sliding velocity
    assert np.allclose(np.linalg.norm(f, axis=1)[inside], 0.05 * F[inside], rtol=1e-6)
    assert np.max(np.abs(np.einsum("ni,ni->n", f, n))) < 1e-12 * np.max(np.abs(f))
    assert np.all(np.einsum("ni,ni->n", f, v)[inside] < 0)
    assert v[:, 0] == pytest.approx(10.0, rel=1e-3)


def test_dynamic_jacobians_equal_finite_differences():
    # (elastic snow: with a groove the law's state is sampled where the ski is, and the Jacobian
    # takes that state as fixed within a step, see foundation.py)
    ski = driven(elements=6)
    ski.settle(700.0)
    ski.frame.set_motion(0.0, 10.0, 0.4)                                 # a turning frame
    rng = np.random.default_rng(3)
    ski.foundation.wall.deflection[:] = 0.004 * rng.random(ski.foundation.wall.deflection.size)
    q, v = ski.ski_coordinates()
    q = q + 1e-4 * rng.standard_normal(q.size)
    v = v + 0.3 * rng.standard_normal(v.size)
    t, n, h = 0.01, q.size, 1e-7
    Kq, Kv = (dense(k, n) for k in ski.jacobian_triplets(q, v, t))
    force = lambda q_, v_: ski.foundation.dynamic_force(q_, v_, t) + ski.external_force(q_, v_, t)  # noqa: E731

    def central(step, j, of_velocity):
        e = np.zeros(n)
        e[j] = step
        if of_velocity:
            return (force(q, v + e) - force(q, v - e)) / (2 * step)
        return (force(q + e, v) - force(q - e, v)) / (2 * step)

    for K, of_velocity in ((Kq, False), (Kv, True)):
        F = np.column_stack([central(h, j, of_velocity) for j in range(n)])
        F2 = np.column_stack([central(2 * h, j, of_velocity) for j in range(n)])
        scale = np.max(np.abs(F))
        # a column whose differences disagree between h and 2h straddles a kink of the force
        # (a contact edge, the wall's yield): the derivative is not defined there
        smooth = np.max(np.abs(F - F2), axis=0) <= 1e-7 * scale
        assert smooth.mean() > 0.9
        assert np.max(np.abs(K - F)[:, smooth]) <= 1e-6 * scale
    both = dense(ski.combined_jacobian(q, v, t, 0.7, -1.3), n)
    assert np.max(np.abs(both - (0.7 * Kq - 1.3 * Kv))) <= 1e-12 * np.max(np.abs(Kq))


def test_the_wall_is_elastic_up_to_the_shear_limit_and_one_sided():
    g = SideGuidance(p_ult=100e3, stiffness=6.25e6)
    k = 6.25e6
    yield_deflection = 100e3 / k                                        # 16 mm
    delta = np.array([-0.01, -1e-3, 1e-3, 4e-3, 0.5 * yield_deflection, 3 * yield_deflection, 0.2])
    p, dp = g.pressure(delta, k)
    by_hand = np.clip(k * delta, 0.0, 100e3)
    far = (np.abs(delta) > 1e-3) & (np.abs(delta - yield_deflection) > 0.5 * yield_deflection)
    # smooth corners: within 1 % of the piecewise-linear law away from them
    assert np.allclose(p[far], by_hand[far], rtol=0.01, atol=1.0)
    # smooth saturation x / (1 + x^4)^(1/4): 1 - 1/(4 x^4) = 1 - 1.0e-5 at x = 12.5
    assert p[0] < 1.0 and p[-1] == pytest.approx(100e3, rel=2e-5)
    assert dp[2] == pytest.approx(k, rel=0.01) and dp[-1] < 1e-3 * k
    # commit: the wall follows an edge moving out (delta >= 0) and yields to one pressing in
    state = g.committed(np.full(3, 0.005), np.full(3, -0.3), np.full(3, 0.03), np.array([-0.002, 0.004, 0.05]),
                        np.zeros((3, 2)), np.tile([0.0, 1.0], (3, 1)), k)
    assert np.allclose(state.deflection, [0.0, 0.004, yield_deflection]) and state.active.all()


def test_line_force_at_yield_is_the_ultimate_shear_pressure_times_the_embedded_depth():
    g = SideGuidance(p_ult=80e3)
    e0, t, w = np.array([0.004]), np.array([-0.25]), np.array([0.03])
    depth = e0 + 0.25 * 0.03                                              # the deeper edge, Eq. 5.7
    state = WallState(np.array([1.0]), np.zeros((1, 2)), np.array([[0.0, 1.0]]), np.array([True]))
    terms, _ = g.terms(e0, t, w, None, None, state, np.zeros((1, 2)), np.eye(2, 3), np.eye(3, 2), 6.25e6,
                       jacobian=False)
    # smooth saturation x / (1 + x^4)^(1/4) at x = k_w delta / p_ult = 78: 1 - 1/(4 x^4) = 1 - 7e-9
    assert np.linalg.norm(terms.force[0]) == pytest.approx(80e3 * depth[0], rel=1e-7)
    assert terms.capacity[0] == pytest.approx(80e3 * depth[0], rel=1e-12)
    assert terms.force[0, 1] < 0                                          # it pushes the ski out of the wall


def test_bad_laws_are_refused():
    with pytest.raises(ValueError, match="p_ult must be a positive"):
        SideGuidance(p_ult=0.0)
    with pytest.raises(ValueError, match="relaxation must be >= 0"):
        SideGuidance(relaxation=-1.0)
    from exudyn_models.foundation import CoulombFriction
    with pytest.raises(ValueError, match="mu must be >= 0"):
        CoulombFriction(-0.1)
    with pytest.raises(ValueError, match="unknown drive 'wheels'"):
        driven(drive="wheels")


def test_the_wall_takes_the_laws_own_stiffness_unless_given():
    from exudyn_models.snow import ElasticSnow, HypoplasticSnow, NonlinearSnow, ScaledSnow, SnowLaw

    wall = SideGuidance(p_ult=100e3)
    assert wall.wall_stiffness(ElasticSnow(3e7)) == 3e7
    assert wall.wall_stiffness(HypoplasticSnow(2e7)) == 2e7                     # its virgin loading
    assert wall.wall_stiffness(NonlinearSnow(1e4, 5e7)) == 5e7                  # b of p = a + b e
    assert wall.wall_stiffness(ScaledSnow(ElasticSnow(1e7), 3.0)) == 3e7
    assert SideGuidance(p_ult=100e3, stiffness=4e6).wall_stiffness(ElasticSnow(3e7)) == 4e6
    with pytest.raises(ValueError, match="give the wall's stiffness"):
        wall.wall_stiffness(SnowLaw())
