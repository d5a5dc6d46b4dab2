"""Inverse dynamics of the planar skier (seed 3.2.4) against closed forms, an independent
forward simulation and an independently written Newton-Euler recursion; noisy landmarks; Tab. 3.2."""
import math

import numpy as np
import pytest

from analysis.motion.anthropometry import EXAMPLE_MEASURES, Anthropometry
from analysis.motion.forward_dynamics import ForwardDynamics
from analysis.motion.inverse_dynamics import SEED_TABLE_3_2, InverseDynamics, Landmarks, joint_loads
from analysis.motion.segments import Joint, LinkedSegments, Segment, rotate
from analysis.motion.synthetic_motion import landing

G = 9.806
LANDMARKS = ("ski_tip", "ski_tail", "ankle", "knee", "hip", "waist", "neck", "vertex", "shoulder", "elbow", "wrist")


@pytest.fixture(scope="module")
def model():
    return Anthropometry(EXAMPLE_MEASURES).skier()


@pytest.fixture(scope="module")
def sim(model):
    return landing(model)


def _noisy(sim, sigma, seed=0):
    rng = np.random.default_rng(seed)
    pts = sim.landmarks()
    return Landmarks(t=sim.t, frames=np.arange(sim.t.size),
                     positions={n: pts[n] + rng.normal(0.0, sigma, pts[n].shape) for n in LANDMARKS})


def test_inverted_pendulum_closed_form():
    """One rod on a fixed base: T = (I + m c^2) theta'' - m g c sin(theta), F = m (a - g)."""
    m, inertia, c = 3.0, 0.05, 0.3
    base = Segment("base", 1.0, 1.0, {"pivot": (0.0, 0.0), "top": (0.0, 0.1)}, ("pivot", "top"))
    rod = Segment("rod", m, inertia, {"pivot": (0.0, -c), "tip": (0.0, 0.2)}, ("pivot", "tip"))
    model = LinkedSegments([base, rod], [Joint("base", "rod", "pivot")], root="base")
    t = np.linspace(0, 1, 11)
    th, thd, thdd = 0.4 * np.sin(3 * t), 1.2 * np.cos(3 * t), -3.6 * np.sin(3 * t)
    y = np.zeros((t.size, 6))
    y[:, 3:5] = c * np.stack([np.sin(th), np.cos(th)], axis=1)
    y[:, 5] = th
    ydd = np.zeros_like(y)
    ydd[:, 3] = c * (thdd * np.cos(th) - thd ** 2 * np.sin(th))
    ydd[:, 4] = c * (-thdd * np.sin(th) - thd ** 2 * np.cos(th))
    ydd[:, 5] = thdd
    loads = joint_loads(model, t, y, ydd, g=G)
    assert np.allclose(loads.joint_moment["pivot"], (inertia + m * c ** 2) * thdd - m * G * c * np.sin(th))
    force_on_rod = m * (ydd[:, 3:5] - [0.0, -G])
    assert np.allclose(loads.joint_force["pivot"], -force_on_rod)   # on the base by the rod


def test_dae_matches_the_forward_simulation_exactly(model, sim):
    loads = joint_loads(model, sim.t, sim.y, sim.ydd, g=G)
    scale = np.abs(sim.torques).max()
    for j in model.joints:
        assert np.allclose(loads.joint_moment[j.point], sim.joint_torque(j.point), atol=1e-9 * scale)
    F = sim.knee_force_on_shank()
    assert np.allclose(loads.joint_force["knee"], F, atol=1e-9 * np.abs(F).max())
    knee = loads.knee()
    assert np.allclose(knee.moment, -sim.joint_torque("knee"), atol=1e-9 * scale)


def _newton_euler(model, y, ydd):
    """Separately written recursion from the free ends to the root: joint forces and torques."""
    force, torque = {}, {}
    for name in reversed(model.order()):
        if name == model.root:
            continue
        i = model.index(name)
        seg = model.segment(name)
        j = model.parent_joint(name)
        F = seg.mass * (ydd[:, 3 * i:3 * i + 2] - np.array([0.0, -G]))   # on i by its parent, plus children
        rJ = np.stack(rotate(y[:, 3 * i + 2], *seg.point(j.point)), axis=1)
        T = seg.inertia * ydd[:, 3 * i + 2]
        for c in model.joints:
            if c.parent == name:
                Fc = force[c.child]                                          # on the child by i
                F = F + Fc
                rc = np.stack(rotate(y[:, 3 * i + 2], *seg.point(c.point)), axis=1)
                T = T + torque[c.child] + (rc[:, 1] * Fc[:, 0] - rc[:, 0] * Fc[:, 1])
        force[name] = F
        torque[name] = T - (rJ[:, 1] * F[:, 0] - rJ[:, 0] * F[:, 1])
    return force, torque


def test_dae_matches_newton_euler_on_arbitrary_kinematics(model):
    """Prescribed smooth angles (not a solution of any torque law): both methods agree."""
    fd = ForwardDynamics(model, lambda t: (np.array([t, 0.1 * t ** 2]), np.array([1.0, 0.2 * t]),
                                           np.array([0.0, 0.2]), 0.3 + 0.1 * t, 0.1, 0.0),
                         lambda t, q, qd: np.zeros(len(model.joints)))
    rng = np.random.default_rng(3)
    amp, freq, base = rng.uniform(0.1, 0.5, 7), rng.uniform(1, 4, 7), rng.uniform(-1, 1, 7)
    t = np.linspace(0, 1, 9)
    N = len(model.segments)
    y, ydd = np.zeros((t.size, 3 * N)), np.zeros((t.size, 3 * N))
    for k, tk in enumerate(t):
        th = base + amp * np.sin(freq * tk)
        thd = amp * freq * np.cos(freq * tk)
        thdd = -amp * freq ** 2 * np.sin(freq * tk)
        phi, rate, pos, vel, jac, bias, pdd0 = fd.kinematics(tk, th, thd)
        for s in model.names:
            i = model.index(s)
            y[k, 3 * i:3 * i + 2], y[k, 3 * i + 2] = pos[s], phi[s]
            ydd[k, 3 * i:3 * i + 2] = jac[s] @ thdd + bias[s]
            ydd[k, 3 * i + 2] = pdd0 if s == model.root else thdd[fd.dof[s]]
    loads = joint_loads(model, t, y, ydd, g=G)
    force, torque = _newton_euler(model, y, ydd)
    for j in model.joints:
        assert np.allclose(loads.joint_moment[j.point], torque[j.child], rtol=1e-9, atol=1e-8)
        # joint_force is what the child exerts on the parent, the recursion gives the reverse
        assert np.allclose(loads.joint_force[j.point], -force[j.child], rtol=1e-9, atol=1e-8)


def _rms_relative(est, true):
    return float(np.sqrt(np.mean((est - true) ** 2)) / np.abs(true).max())


def test_noisy_landmarks_recover_knee_loads(model, sim):
    """5 mm landmark noise at 180 Hz, cubic smoothing splines (GCV), 20 frames dropped at each end:
    RMS errors of shear, compression and moment below 10 % of their peak.  The 10 % is the accuracy
    the knee analysis promises its users at the noise of careful video digitization (the seed's
    reconstructions err by 1 to 3 cm, ch. 1 and 3, so 5 mm is a demanding but reachable landmark
    error); it is a requirement set for the tool, not fitted to this run."""
    est = InverseDynamics(model).run(_noisy(sim, 0.005)).knee()
    keep = slice(20, sim.t.size - 20)
    true = joint_loads(model, sim.t[keep], sim.y[keep], sim.ydd[keep], g=G).knee()
    assert np.allclose(est.t, true.t)
    for name in ("shear", "compression", "moment"):
        assert _rms_relative(getattr(est, name), getattr(true, name)) < 0.10, name


def test_errors_grow_with_the_landmark_noise(model, sim):
    keep = slice(20, sim.t.size - 20)
    true = joint_loads(model, sim.t[keep], sim.y[keep], sim.ydd[keep], g=G).knee()
    errors = [_rms_relative(InverseDynamics(model).run(_noisy(sim, s)).knee().compression, true.compression)
              for s in (0.001, 0.005, 0.02)]
    assert errors[0] < errors[1] < errors[2]


def test_landing_magnitudes_compare_with_seed_table_3_2(model, sim):
    """Plausibility: the synthetic landing's extremes have the seed's signs and lie within a factor 2
    of the seed's own inverse-dynamics row (880 N, -2200 N, -790 N m)."""
    ext = joint_loads(model, sim.t, sim.y, sim.ydd, g=G).knee().extremes()
    for key, seed in SEED_TABLE_3_2["present study"].items():
        if seed is None:
            continue
        assert np.sign(ext[key]) == np.sign(seed), key
        assert 0.5 <= ext[key] / seed <= 2.0, (key, ext[key])


def test_bad_landmarks_are_named(model, sim, tmp_path):
    lm = _noisy(sim, 0.0)
    lm.positions["hip"] = lm.positions["knee"].copy()
    with pytest.raises(ValueError, match="frame 0: the landmarks of segment 'thigh' .* coincide"):
        InverseDynamics(model).run(lm)
    from analysis.cases import write_table
    path = write_table(tmp_path / "lm.csv", {"frame": [0, 0, 1], "t": [0.0, 0.0, 0.01],
                                             "landmark": ["knee", "hip", "knee"], "x": [0.0, 0.1, 0.0],
                                             "z": [0.5, 0.9, 0.5]})
    with pytest.raises(ValueError, match="landmark 'hip' is missing in frame 1"):
        Landmarks.read(path)
