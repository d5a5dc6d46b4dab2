"""The Exudyn beam on an elastic foundation against Hetényi's closed forms.

Free-free beam of length L on a Winkler foundation of modulus k_l = k 2w
[N/m^2] with a central point load P, lambda = (k_l / (4 EI))^(1/4)
(M. Hetényi, Beams on Elastic Foundation, 1946, Sec. 17):

    y_centre = P lambda / (2 k_l) (cosh lL + cos lL + 2) / (sinh lL + sin lL)
    y_end    = 2 P lambda / k_l cosh(lL/2) cos(lL/2) / (sinh lL + sin lL)

On snow that only pushes, the ends of a long beam lift off: the contact length
under a point load is pi/lambda whatever the load, and the same formula holds
with L replaced by pi/lambda (then y_end = 0 at the lift-off points).
"""
import numpy as np
import pytest

from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski import Ski
from exudyn_models.snow import ElasticSnow

L, EI, K, W = 1.6, 250.0, 6.25e6, 0.035
K_LINE = K * 2 * W
LAM = (K_LINE / (4 * EI)) ** 0.25


def hetenyi(P, length):
    lL = LAM * length
    yc = P * LAM / (2 * K_LINE) * (np.cosh(lL) + np.cos(lL) + 2) / (np.sinh(lL) + np.sin(lL))
    ye = 2 * P * LAM / K_LINE * np.cosh(lL / 2) * np.cos(lL / 2) / (np.sinh(lL) + np.sin(lL))
    return yc, ye


def uniform_ski():
    x = np.linspace(-L / 2, L / 2, 11)
    ones = np.ones_like(x)
    return Ski(x=x, half_width=W * ones, thickness=0.02 * ones, camber=0 * ones, EI=EI * ones,
               GJ=1.2 * EI * ones, line_density=1e-9 * ones, name="uniform")


def sinking(P, planar, elements, two_sided=True):
    system = SkiSystem(uniform_ski(), ElasticSnow(K, two_sided=two_sided), elements=elements, planar=planar,
                       dead_load=False, boot_half_length=0.0)
    system.set_loads(BootLoad(P, half_length=0.0))
    ok, q, message = system.solve_static()
    assert ok, message
    z = (system.q_ref + q).reshape(-1, system.element.coordinates_per_node)[:, 1 if planar else 2]
    return -z[system.mesh.binding_node], -z[0], -z[-1], system, q


@pytest.mark.parametrize("planar", [True, False], ids=["Cable2D", "Beam3D"])
def test_two_sided_foundation_default_mesh_within_one_percent(planar):
    yc, ye = hetenyi(700.0, L)
    c, e0, e1 = sinking(700.0, planar, 32)[:3]
    assert c == pytest.approx(yc, rel=0.01)
    assert e0 == pytest.approx(ye, rel=0.01) and e1 == pytest.approx(ye, rel=0.01)


def test_refinement_converges_to_hetenyi_for_the_euler_bernoulli_cable():
    yc, ye = hetenyi(700.0, L)
    errors = [abs(sinking(700.0, True, n)[0] / yc - 1) for n in (8, 16, 32)]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-4


def test_refinement_of_the_3d_beam_converges():
    # ObjectANCFBeam is shear deformable (a Timoshenko beam): it converges to a limit a few
    # tenths of a percent softer than Hetényi's Euler-Bernoulli beam; the differences
    # between successive meshes shrink at second order
    centres = [sinking(700.0, False, n)[0] for n in (16, 32, 64)]
    d1, d2 = abs(centres[1] - centres[0]), abs(centres[2] - centres[1])
    assert d2 < d1 / 2.5
    yc, _ = hetenyi(700.0, L)
    assert 0 < centres[-1] / yc - 1 < 0.005


@pytest.mark.parametrize("P", [200.0, 700.0, 2000.0])
@pytest.mark.parametrize("planar", [True, False], ids=["Cable2D", "Beam3D"])
def test_contact_only_snow_contact_length_is_pi_over_lambda(P, planar):
    c, _, _, system, q = sinking(P, planar, 32, two_sided=False)
    yc, _ = hetenyi(P, np.pi / LAM)
    assert c == pytest.approx(yc, rel=0.01)
    maps = system.element.point_maps(system.mesh, np.linspace(-L / 2, L / 2, 4001))
    s = system.foundation.surface(system.q_ref + q, maps)
    contact = np.sum(s.e0 > 0) * L / 4000
    assert contact == pytest.approx(np.pi / LAM, rel=0.01)
