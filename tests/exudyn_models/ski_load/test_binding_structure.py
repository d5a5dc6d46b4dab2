"""An effect outside the library on a ski_load (issue: point at what explains it): a binding plate that
stiffens the ski threefold over |x| < 0.25 m, from the independent finite-difference beam on snow.  No
library effect explains it (stiffness_scale soaks it up at a factor beyond its physical range: suspicious);
the structure report names the closeness to the binding first."""
import numpy as np

from analysis.cases import load_case
from analysis.diagnosis import diagnose
from exudyn_models.ski_load.experiment import SkiLoadExperiment
from exudyn_models.ski_load.independent import Design, write_case


def test_a_stiffening_under_the_binding_is_unexplained_and_located_there(tmp_path):
    sigma = 2e-5
    folder, _, x, clean = write_case(tmp_path / "plate", effects={"binding_stiffening": 2.0}, design=Design(),
                                     sigma=sigma, seed=11)
    exp = SkiLoadExperiment.from_case(load_case(folder), elements=12)
    d = diagnose(exp)
    assert d.base.rms > 5 * sigma
    assert d.unexplained or d.suspicions
    top = d.structure[0]
    assert top.feature in ("binding_proximity", "binding_distance"), [s.feature for s in d.structure]
    assert top.unit in ("-", "m")
    assert "binding" in d.structure_text()
