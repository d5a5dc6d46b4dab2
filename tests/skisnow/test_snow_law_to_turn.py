"""The documented chain: a snow law fitted to the bundled penetration tests (abstract 6.5)
drives the carved turn (Sec. 5.2) -- docs/material.md, then docs/ski.md, copied literally.

The bundled tests' median hardness H = 3.9 N/mm^3 is hard packed snow (abstract 6.5:
0.1 N/mm^3 groomed new snow to 70 N/mm^3 ice), b = c4 H about 2e9 N/m^3, some 300 times
the soft snow of Sec. 5.2.  The result must be the hard-snow limit of Howe's theory.
"""
import contextlib
import io
import json
import math
from pathlib import Path

import pytest

from skisnow.cli import main

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "material"


def skisnow(*args) -> str:
    """The command as ``skisnow ARGS`` runs it (in this process: no interpreter start); its stdout."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    assert code == 0, err.getvalue() + out.getvalue()
    return out.getvalue()


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("chain")
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(cwd)
        skisnow("material", "snowtest", "--penetration", str(DATA / "penetration.csv"), "--terms", "select",
                "--law-json", "law.json", "--shear", str(DATA / "shear.csv"))
        turn = skisnow("turn", "--snow-law", "law.json", "--shear-limit", "150e3", "--json", "--no-plots")
    return json.loads((cwd / "law.json").read_text()), json.loads(turn)


def test_the_fitted_law_carries_the_ski_as_a_pressure_per_area_at_its_hardness(chain):
    law, turn = chain
    assert turn["converged"] is True
    # the law of abstract 6.5 in SI at the ski's edge angle: the largest pressure sits where
    # the edge penetrates deepest, p = a(phi) + c4 H e (the 0.1 mm ramp lies below e)
    phi, H = math.radians(turn["phi_deg"]), law["hardness"]
    a = law["c1"] * phi + law["c2"] * H + law["c3"] * phi ** 2 * H
    assert turn["max_penetration"] > 1e-4
    assert turn["max_pressure"] == pytest.approx(a + law["c4"] * H * turn["max_penetration"], rel=1e-3)
    # every pressure in the contact is at least a(phi) ~ 0.76 MPa > 150 kPa: the carve breaks
    # out, as Sec. 5.2 warns for pressures above the ultimate shear pressure
    assert a > 150e3 and turn["exceeds_shear_limit"] is True


def test_hard_snow_gives_howes_hard_snow_radius(chain):
    _, turn = chain
    # Howe's soft-snow radius (Eq. 5.4) departs from the hard-snow one (Eq. 5.3) by about
    # e sin(phi) cos(phi) / D: below 3 % for e < 1 mm and the side cut D = 20 mm of ski A,
    # where the soft snow of Tab. 5.3 (ski A, 9 m/s, beta = 90 deg) gives r = 8.75 m = 0.79 r_hard
    assert 0 < turn["penetration_depth"] < turn["max_penetration"] < 1e-3
    assert turn["r"] == pytest.approx(turn["r_hard"], rel=0.03)
    assert turn["r"] / turn["r_hard"] > 8.75 / 11.14
    # the skiing equation's loads (Eq. 5.10-5.13) at that radius
    v, m, alpha, g = 9.0, 80.0, math.radians(20), 9.81
    lateral = m * v ** 2 / turn["r"]
    assert turn["phi_deg"] == pytest.approx(math.degrees(math.atan(lateral / (m * g * math.cos(alpha)))), abs=0.05)
    # a hard snow touches along the edge only: far less contact than Tab. 5.4's 0.16 on soft snow
    assert 0 < turn["contact_ratio"] < 0.16 / 4
