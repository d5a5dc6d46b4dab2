"""A snow law fitted to penetration tests (abstract 6.5) drives the flexible ski directly."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from analysis.material.snow_penetration import PenetrationData, PenetrationLaw
from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski import ski_A
from exudyn_models.snow import NonlinearSnow, snow_law_from_file
from exudyn_models.solvers import solve_static

DATA = Path(__file__).parents[2] / "data" / "material" / "penetration.csv"


@pytest.fixture(scope="module")
def fit():
    return PenetrationLaw().fit(PenetrationData.read(DATA))


def test_fitted_law_is_the_pressure_of_the_fit(fit):
    H = 2e9
    for beta in (0.3, 0.9):
        law = NonlinearSnow.from_fit(fit, edge_angle=beta, hardness=H, ramp=0.0)
        e = np.array([5e-4, 2e-3])
        assert np.allclose(law.pressure(e)[0], fit.pressure(e, beta, H), rtol=1e-10)
    # the same law follows the edge angle of the ski
    law = NonlinearSnow.from_fit(fit, hardness=H, ramp=0.0)
    assert law.at_edge_angle(0.9).a == pytest.approx(NonlinearSnow.from_fit(fit, edge_angle=0.9, hardness=H).a)


def test_the_ski_solves_on_the_fitted_law_from_its_json(fit, tmp_path):
    path = tmp_path / "law.json"
    doc = fit.to_dict()
    doc["hardness"] = 1e8          # the user's snow: soft groomed snow, 0.1 N/mm^3 (abstract 6.5)
    path.write_text(json.dumps(doc))
    law = snow_law_from_file(path)
    system = SkiSystem(ski_A(), law, elements=16)
    sol = solve_static(system, BootLoad(1000.0), math.radians(40))
    assert sol.snow_force[2] == pytest.approx(system.applied_force * math.cos(math.radians(40)), rel=1e-6)
    assert system.foundation.law.a == pytest.approx(law.at_edge_angle(math.radians(40)).a)


def test_bad_law_files_are_named(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"law": "nonlinear", "c1": 1.0}')
    with pytest.raises(ValueError, match=r"bad.json: the snow-law file lacks \['c2', 'c3', 'c4'\]"):
        snow_law_from_file(bad)
    bad.write_text("not json")
    with pytest.raises(ValueError, match="bad.json: cannot read a snow law"):
        snow_law_from_file(bad)
