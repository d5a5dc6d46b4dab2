"""Figures for the three kinds of experiment are written (PNG) and say what was fitted."""
from analysis.cases import load_case
from analysis.pointmass import PathRun, experiment_from_case
from analysis.pointmass.forces import PiecewiseDrag, PiecewiseFriction
from analysis.pointmass.plot import plot_fit
from analysis.pointmass.synthetic import TURN_BREAKS, straight_run_case, traverse_case, turn_data


def test_plots_for_run_traverse_and_path(tmp_path):
    fits = [experiment_from_case(load_case(straight_run_case(tmp_path / "r", seed=1))).fit(),
            experiment_from_case(load_case(traverse_case(tmp_path / "t", seed=1))).fit()]
    track, times, noisy, _ = turn_data(seed=1)
    path = PathRun(track, times, noisy, mass=90.0, air_density=1.1, sigma=0.01)
    fits.append(path.fit(path.model(friction=PiecewiseFriction(TURN_BREAKS), drag=PiecewiseDrag(TURN_BREAKS))))
    for i, fit in enumerate(fits):
        out = plot_fit(fit, tmp_path / "figs" / f"{i}.png")
        assert out.stat().st_size > 20_000
