"""The turn-track generator of the benchmark (analysis/track/synthetic.py): independent of the model it
tests (no import of the turn_track experiment, its effects or its curve), and checked against closed forms:
Howe's circle r = R cos(edge) (Eq. 4.10), a radius growing linearly along the track (the heading
theta(s) = theta0 + ln(1 + g s) / (g r0) of kappa = 1 / (r0 (1 + g s))), and the mis-surveyed frame of
``rotated_survey`` (a circle seen through a linear map is an ellipse with the map's singular values as
semi-axes)."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.track.synthetic import DESIGNS, OUTSIDE, survey_map, true_radius, true_track, turn_tracks

ROOT = Path(__file__).resolve().parents[3]
MODEL = ("analysis.track.experiment", "analysis.track.effects", "analysis.track.turn_curve", "analysis.howe",
         "analysis.diagnosis.engine", "analysis.diagnosis.experiment", "exudyn")


def test_the_generator_imports_no_model_code(tmp_path):
    code = ("import json, sys\n"
            "from analysis.track.synthetic import write_turn_case\n"
            f"write_turn_case({str(tmp_path / 'case')!r}, 'rotated_survey', 0.2, noise='outliers', seed=3)\n"
            "print(json.dumps(sorted(sys.modules)))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60,
                         env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr
    loaded = json.loads(out.stdout.splitlines()[-1])
    assert "analysis.track.synthetic" in loaded
    assert [m for m in loaded if m.startswith(MODEL)] == []
    assert (tmp_path / "case" / "case.toml").is_file()


def test_howe_circle_points_lie_on_the_circle_at_their_arc_lengths():
    design = DESIGNS["sweep"]
    edge = math.radians(25.0)
    r = true_radius(None, 0.0, design, edge)(np.array([3.0]))[0]
    assert r == pytest.approx(design.sidecut_radius * math.cos(edge), rel=1e-15)
    s = np.linspace(0.0, 30.0, 31)
    x, y, th = true_track(true_radius(None, 0.0, design, edge), s, 1.0, 0.4, (2.0, -1.0))
    # chords of a circle: 2 r sin(ds / (2 r)); the heading turns by ds / r
    chord = np.hypot(np.diff(x), np.diff(y))
    assert chord == pytest.approx(2 * r * np.sin(np.diff(s) / (2 * r)), rel=1e-12)
    assert np.diff(th) == pytest.approx(np.diff(s) / r, rel=1e-12)
    assert (x[0], y[0]) == pytest.approx((2.0, -1.0), abs=1e-12)


def test_solve_ivp_track_of_a_growing_radius_against_the_closed_form_heading():
    r0, g = 12.0, 0.01
    s = np.linspace(0.0, 30.0, 16)
    x, y, th = true_track(lambda q: r0 * (1.0 + g * np.asarray(q)), s, -1.0, 1.1)
    assert th == pytest.approx(1.1 - np.log1p(g * s) / (g * r0), abs=1e-9)
    # unit speed along the curve: the arc between samples is at least the chord and close to it
    chord = np.hypot(np.diff(x), np.diff(y))
    assert np.all(chord <= np.diff(s) + 1e-12) and np.all(chord > 0.98 * np.diff(s))


def test_the_rotated_survey_turns_a_circle_into_the_ellipse_of_its_map():
    """Singular values of the map: k and k cos t (k = 1 / sqrt((1 + cos^2 t) / 2)); the points of a full
    circle of radius r about the survey's origin fall between k cos(t) r and k r from it."""
    tilt = math.radians(20.0)
    A = survey_map(tilt, azimuth=0.7, turn=0.05)
    k = 1.0 / math.sqrt(0.5 * (1.0 + math.cos(tilt) ** 2))
    assert np.linalg.svd(A, compute_uv=False) == pytest.approx([k, k * math.cos(tilt)], rel=1e-12)
    phi = np.linspace(0.0, 2 * math.pi, 721)
    q = A @ np.vstack([10.0 * np.cos(phi), 10.0 * np.sin(phi)])
    rho = np.hypot(*q)
    assert rho.max() == pytest.approx(10.0 * k, rel=1e-4) and rho.min() == pytest.approx(10.0 * k * math.cos(tilt),
                                                                                        rel=1e-4)
    assert np.allclose(survey_map(0.0, 0.7, 0.0), np.eye(2))


def test_rotated_survey_tracks_are_the_plain_tracks_through_the_map():
    """Same seed: the rotated survey's noise-free points are the map of a plain case's points drawn with the
    same geometry (the map's two angles are drawn first, so the plain case's points are recomputed here)."""
    assert "rotated_survey" in OUTSIDE
    runs, tracks, truth = turn_tracks("rotated_survey", 0.3, sigma=0.0, seed=4)
    rng = np.random.default_rng(4)
    azimuth, turn = rng.uniform(0.0, math.pi), rng.uniform(-math.radians(5), math.radians(5))
    A = survey_map(0.3, azimuth, turn)
    design = DESIGNS["sweep"]
    for i, row in enumerate(runs):
        edge = math.radians(row["edge_deg"])
        s = np.linspace(0.0, design.length, design.points)
        s[1:-1] += rng.uniform(-0.3, 0.3, design.points - 2) * design.length / (design.points - 1)
        heading, start = rng.uniform(-math.pi, math.pi), (rng.uniform(-50, 50), rng.uniform(-50, 50))
        x, y, _ = true_track(true_radius(None, 0.0, design, edge), s, 1.0 if i % 2 == 0 else -1.0, heading, start)
        rng.standard_normal(s.size), rng.standard_normal(s.size)        # the (zero) noise draws
        assert np.vstack(tracks[row["run"]]) == pytest.approx(A @ np.vstack([x, y]), abs=1e-9)
    assert truth.effect == "rotated_survey" and truth.value == 0.3
