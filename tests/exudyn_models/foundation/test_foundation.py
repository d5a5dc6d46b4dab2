"""The vectorized foundation: analytic Jacobian against finite differences, resultants."""
import numpy as np
import pytest
from scipy.sparse import coo_matrix

from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski import ski_A
from exudyn_models.snow import ElasticSnow, HypoplasticSnow, NonlinearSnow


def dense(trip, n):
    return coo_matrix((trip[:, 2], (trip[:, 0].astype(int), trip[:, 1].astype(int))), shape=(n, n)).toarray()


@pytest.mark.parametrize("planar, edge, law", [
    (True, 0.0, ElasticSnow(6.25e6)),
    (False, 0.0, ElasticSnow(6.25e6)),
    (False, 0.7, ElasticSnow(6.25e6)),
    (False, 0.4, NonlinearSnow(1e5, 6e7)),
    (False, 0.4, HypoplasticSnow(6.25e6)),
])
def test_jacobian_equals_finite_differences(planar, edge, law):
    system = SkiSystem(ski_A(), law, elements=8, planar=planar)
    system.set_loads(BootLoad(900.0), edge)
    rng = np.random.default_rng(3)
    q = system.q_ref + system.rigid_guess() + 2e-4 * rng.standard_normal(system.n_coordinates)
    f = system.foundation
    J = dense(f.jacobian_triplets(q).copy(), q.size)
    h = 1e-7
    Jfd = np.empty_like(J)
    for j in range(q.size):
        dq = np.zeros(q.size)
        dq[j] = h
        Jfd[:, j] = (f.generalized_force(q + dq) - f.generalized_force(q - dq)) / (2 * h)
    assert np.abs(J - Jfd).max() <= 1e-6 * np.abs(Jfd).max()


def test_generalized_force_of_a_rigid_translation_is_the_resultant():
    # the virtual work of a uniform vertical translation is the total vertical snow force
    system = SkiSystem(ski_A(), ElasticSnow(6.25e6), elements=8)
    system.set_loads(BootLoad(900.0), 0.5)
    q = system.q_ref + system.rigid_guess()
    Q = system.foundation.generalized_force(q)
    force, _ = system.foundation.resultant(q)
    assert Q.reshape(-1, 9)[:, 2].sum() == pytest.approx(force[2], rel=1e-12)
