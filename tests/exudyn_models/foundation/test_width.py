"""Width integration against the seed's closed forms f3, m3 (Sec. 5.2)."""
import numpy as np
import pytest

from exudyn_models.foundation import contact_segment_integral, fixed_points_integral
from exudyn_models.snow import ElasticSnow, HypoplasticSnow, NonlinearSnow, SnowLaw

K = 6.25e6


def seed_f3_m3(h_plus_c, phi, w, k=K):
    """The seed's closed forms with the contact edges e1, e2 (Sec. 5.2), written out literally."""
    t = np.tan(phi)
    e1 = -np.minimum(h_plus_c - w * t, 0.0)
    e2 = -np.minimum(h_plus_c + w * t, 0.0)
    f3 = -k / (2 * t) * (e2 ** 2 - e1 ** 2)
    m3 = k / t ** 2 * ((e2 ** 3 - e1 ** 3) / 3 + h_plus_c * (e2 ** 2 - e1 ** 2) / 2)
    return f3, m3


CASES = [  # (h + c [m], phi [rad], w [m]): partial contact, full contact, no contact, negative angle
    (0.005, 0.4, 0.035), (-0.004, 0.02, 0.03), (0.03, 0.3, 0.035), (-0.012, 1.1, 0.032),
    (0.001, -0.6, 0.035), (-0.002, 0.002, 0.035)]


@pytest.mark.parametrize("hc, phi, w", CASES)
def test_contact_segment_quadrature_reproduces_f3_m3(hc, phi, w):
    I = contact_segment_integral(ElasticSnow(K), np.array([-hc]), np.array([np.tan(phi)]), np.array([w]))
    f3, m3 = seed_f3_m3(hc, phi, w)
    assert I.F[0] == pytest.approx(f3, rel=1e-12, abs=1e-9)
    assert I.M[0] == pytest.approx(m3, rel=1e-12, abs=1e-9)


def test_flat_limit_is_regular():
    # phi -> 0: the closed forms are 0/0; the integral tends to 2 w k e0 and M -> 0
    I = contact_segment_integral(ElasticSnow(K), np.array([0.003]), np.array([0.0]), np.array([0.035]))
    assert I.F[0] == pytest.approx(2 * 0.035 * K * 0.003) and I.M[0] == pytest.approx(0.0)


class PowerSnow(SnowLaw):
    """A user's law in a few lines: p = k e^n (e > 0)."""

    def __init__(self, k, n):
        self.k, self.n = k, n

    def pressure(self, e, state=None):
        e = np.maximum(e, 0.0)
        return self.k * e ** self.n, self.n * self.k * e ** (self.n - 1)


@pytest.mark.parametrize("law, rtol", [(ElasticSnow(K), 1e-6), (NonlinearSnow(2e5, 5e7, ramp=0.0), 1e-6),
                                       (NonlinearSnow(2e5, 5e7, ramp=2e-3), 1e-6),
                                       # a non-polynomial user law: consistent up to the quadrature error
                                       (PowerSnow(3e9, 1.5), 2e-3)])
def test_derivatives_equal_finite_differences(law, rtol):
    e0 = np.array([0.004, -0.003, 0.01, 0.002])
    t = np.array([0.5, 0.3, 1.2, -0.4])
    w = np.full(4, 0.034)
    I = contact_segment_integral(law, e0, t, w)
    h = 1e-8
    for name, de0, dt in (("e0", h, 0.0), ("t", 0.0, h)):
        plus = contact_segment_integral(law, e0 + de0, t + dt, w)
        minus = contact_segment_integral(law, e0 - de0, t - dt, w)
        dF = (plus.F - minus.F) / (2 * h)
        dM = (plus.M - minus.M) / (2 * h)
        scale_F, scale_M = np.abs(dF).max(), np.abs(dM).max()
        assert np.allclose(getattr(I, f"F_{name}"), dF, rtol=rtol, atol=1e-7 * scale_F), name
        assert np.allclose(getattr(I, f"M_{name}"), dM, rtol=rtol, atol=1e-7 * scale_M), name


def test_power_law_against_its_closed_form():
    # int_ya^yb k (e0 - t y)^n dy = k (e0 + t w)^(n+1) / ((n+1) t) for contact on y < e0/t
    law, e0, t, w = PowerSnow(3e9, 1.5), 0.004, 0.6, 0.035
    I = contact_segment_integral(law, np.array([e0]), np.array([t]), np.array([w]), n_points=12)
    exact = 3e9 * (e0 + t * w) ** 2.5 / (2.5 * t)
    assert I.F[0] == pytest.approx(exact, rel=1e-6)


def test_fixed_strips_stay_within_the_midpoint_bound():
    # laws with memory use n fixed strips; the only inexact strip is the one the contact
    # edge cuts, where the midpoint rule errs by at most k |t| dy^2 / 4
    law = HypoplasticSnow(K)
    e0, t, w = np.array([0.004]), np.array([0.5]), np.array([0.035])
    exact = contact_segment_integral(ElasticSnow(K), e0, t, w)
    for n in (8, 16, 32, 64, 128):
        I, _ = fixed_points_integral(law, e0, t, w, law.initial_state((1, n)), n)
        dy = 2 * w[0] / n
        assert abs(I.F[0] - exact.F[0]) <= K * abs(t[0]) * dy ** 2 / 4, n
