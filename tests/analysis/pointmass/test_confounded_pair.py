"""A confounded pair on a straight run (docs/cases.md: the lower-AIC effect is added, the pair listed,
the separating measurement stated): speed-dependent friction on the `bowl` run, where a drag crisis
changes the photocell times the same way (cosine 0.99 of the residual changes on noise-free data).
The two are the candidates (load_friction, the third effect of the straight run, rises with the speed on
this run too, and on this noise draw it would be ranked above both)."""
import json

import numpy as np
import pytest

from analysis.diagnosis import diagnose
from analysis.pointmass.hidden_effects import DESIGNS, write_friction_case

PAIR = {"velocity_friction", "reynolds_drag"}


def test_the_lower_aic_member_of_a_confounded_pair_is_added_and_both_are_listed(tmp_path):
    d = DESIGNS["bowl"]
    write_friction_case(tmp_path / "case", "velocity_friction", 7.35e-5, design=d, seed=41)   # 4 sigma
    dg = diagnose(tmp_path / "case", candidates=sorted(PAIR))
    rows = {r.id: r for r in dg.ranking.rows}
    pair = next(p for p in dg.ranking.pairs if set(p.effects) == PAIR)
    first = min(PAIR, key=lambda e: rows[e].delta_aic)
    other = (PAIR - {first}).pop()
    assert dg.verdict == "confounded" and dg.missing_effect == first
    assert dg.final.effects[0] == first
    # the error falls to the noise with either member; the ladder shows the alternative
    assert dg.final.rms <= 1.2 * d.sigma < dg.base.rms
    alt = dg.rungs[1].alternatives
    assert [a.added for a in alt] == [other] and alt[0].model.rms <= 1.2 * d.sigma
    # the separating measurement in numbers: a speed outside the measured range, held for a time
    sep = pair.separation
    lo, hi = sep["data_range"]
    assert sep["at"] > hi or sep["at"] < lo
    assert 0 < sep["duration"] <= 10.0 and "m/s" in sep["text"] and " s separates " in sep["text"]
    # the claim is checked on the fitted decelerations themselves: holding that speed for that time moves
    # the photocell times apart by 3 sigma (0.5 dA T^2 / v), dA beyond the offset over the measured speeds
    exp = dg.experiment
    ma, mb = (rows[e].model for e in pair.effects)
    # the offset the other parameters absorb over the measured speeds, as the report's curves carry it
    # (b shifted by it); it must equal the mean difference of the fitted decelerations over those speeds
    curves = sep["curves"]
    shift = np.asarray(curves["b"]) - exp.deceleration(mb, curves["x"])
    assert np.ptp(shift) <= 1e-12 * max(1.0, abs(shift[0]))
    offset = float(shift[0])
    measured = (np.asarray(curves["x"]) >= lo) & (np.asarray(curves["x"]) <= hi)
    diff = exp.deceleration(ma, curves["x"]) - exp.deceleration(mb, curves["x"])
    assert offset == pytest.approx(np.mean(diff[measured]), rel=1e-9)
    gap = abs(exp.deceleration(ma, [sep["at"]])[0] - exp.deceleration(mb, [sep["at"]])[0] - offset)
    assert 0.5 * gap * sep["duration"] ** 2 / sep["at"] == pytest.approx(3 * d.sigma, rel=1e-9)
    text = dg.verdict_text()
    assert first in text and other in text and "To separate them" in text and sep["text"] in text
    doc = json.loads(json.dumps(dg.to_json()))
    assert doc["missing_effect"] == first and doc["verdict"] == "confounded"
    assert any(set(c["effects"]) == PAIR and c["separation"]["at"] == sep["at"] for c in doc["confounded"])
    assert doc["ladder"][1]["alternatives"][0]["added"] == other
    html = dg.report(tmp_path / "r.html").read_text()
    assert f"Where {pair.effects[0]} and {pair.effects[1]} part" in html
    assert "or " + alt[0].model.label in dg.ladder.table()
