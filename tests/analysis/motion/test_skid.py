"""Skidding from ski tracks (seed abstract 6.4) on synthetic carved and skidded giant-slalom turns."""
import math

import numpy as np
import pytest

from analysis.cases import write_table
from analysis.motion.skid import SkidAnalysis
from analysis.motion.ski_points import SkiPoints
from analysis.motion.slope import SlopePlane
from analysis.motion.synthetic_tracks import exact_area, giant_slalom_tracks, straight_sideslip

SIGMA = 0.01            # 1 cm per coordinate (the seed's digitizing errors were 1-2 cm)
SKI = 1.8               # m, tail to tip
ALPHA_FLOOR = math.sqrt(2) * SIGMA / SKI          # rad: axis direction error of one unsmoothed frame
AREA_FLOOR = 3 * math.sqrt(2) * SIGMA             # m^2/m: three segments, each with that error
SKID = dict(skid_inner_deg=7.0, skid_outer_deg=2.0)   # the thesis, abstract 6.4: peaks about 7 deg inner, 1-2 deg outer


def test_straight_sideslip_closed_form():
    res = SkidAnalysis().run(straight_sideslip(alpha_deg=5.0))
    assert np.allclose(res.alpha, math.radians(5.0), atol=1e-6)
    assert np.allclose(res.area, SKI * math.sin(math.radians(5.0)), rtol=1e-6)


def test_noise_free_carving_has_no_skidding_and_finds_the_turns():
    tracks = giant_slalom_tracks()
    res = SkidAnalysis(slope=tracks.slope).run(tracks.points)
    assert np.max(np.abs(res.alpha)) < math.radians(0.1)
    assert np.max(res.area) < 0.001                                # < 0.1 cm^2 per cm
    assert np.allclose(res.edge_changes, tracks.edge_changes, atol=0.02)   # one frame at 50 Hz
    assert [t.inner for t in res.turns] == tracks.inner
    apex = [t.min_radius for t in res.turns if t.complete]
    assert np.allclose(apex, 20.0, rtol=0.02)


def test_noisy_carving_stays_at_the_noise_floor():
    tracks = giant_slalom_tracks(np.random.default_rng(1), sigma=SIGMA)
    res = SkidAnalysis(slope=tracks.slope).run(tracks.points)
    assert np.sqrt(np.mean(res.alpha ** 2)) < ALPHA_FLOOR
    for turn in res.turns:
        for ski in turn.skis.values():
            assert ski["mean_area_cm2_per_cm"] < 100 * AREA_FLOOR


def test_skidding_is_recovered():
    tracks = giant_slalom_tracks(np.random.default_rng(2), sigma=SIGMA, **SKID)
    res = SkidAnalysis(slope=tracks.slope).run(tracks.points)
    trim = slice(5, -5)
    assert np.sqrt(np.mean((res.alpha - tracks.alpha[trim]) ** 2)) < ALPHA_FLOOR
    carved = SkidAnalysis(slope=tracks.slope).run(giant_slalom_tracks(np.random.default_rng(2), sigma=SIGMA).points)
    truth = exact_area(SKID, res.t)
    for turn, floor in zip(res.turns, carved.turns):
        m = (res.t >= turn.start) & (res.t <= turn.end)
        for k, ski in enumerate(res.skis):
            true = 100 * truth[m, k].mean()
            noise = floor.skis[ski]["mean_area_cm2_per_cm"]
            assert abs(turn.skis[ski]["mean_area_cm2_per_cm"] - true) < noise + 0.05 * true
        if turn.complete:
            assert turn.skis[turn.inner]["peak_alpha_deg"] == pytest.approx(7.0, abs=math.degrees(3 * ALPHA_FLOOR))
            assert turn.skis[turn.outer]["peak_alpha_deg"] == pytest.approx(2.0, abs=math.degrees(3 * ALPHA_FLOOR))


def test_slope_plane_is_fitted_from_the_points():
    tracks = giant_slalom_tracks()
    plane = SlopePlane.fit(tracks.points.points)
    assert plane.inclination_deg == pytest.approx(16.0, abs=1e-6)


def test_csv_round_trip_and_bad_rows(tmp_path):
    tracks = giant_slalom_tracks()
    path = write_table(tmp_path / "ski.csv", tracks.points.columns())
    back = SkiPoints.read(path)
    assert back.skis == ("left", "right") and np.allclose(back.points, tracks.points.points)
    cols = {k: list(v) for k, v in tracks.points.columns().items()}
    for k in cols:
        cols[k] = cols[k][:-1]                                     # drop the last tip
    path = write_table(tmp_path / "missing.csv", cols)
    with pytest.raises(ValueError, match="ski 'right': point 4 is missing"):
        SkiPoints.read(path)
    cols = {k: list(v)[:16] for k, v in tracks.points.columns().items()}
    cols["point"][3] = 5
    path = write_table(tmp_path / "bad.csv", cols)
    with pytest.raises(ValueError, match=r"line 5, column 'point': point must be 1..4"):
        SkiPoints.read(path)
