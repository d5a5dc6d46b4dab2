"""The ski FMU's parameters with a physical meaning are declared once (fmu_wrappers/ski.py): its
variables and its checks are made from the declarations (the sledge FMU shares the snow's)."""
import pytest

from exudyn_models.turn.knobs import SHEAR_LIMIT
from fmu_wrappers import ski as S
from fmu_wrappers.component import ComponentError, StepRejected
from fmu_wrappers.ski import SkiComponent
from fmu_wrappers.sledge import SledgeComponent
from fmu_wrappers.units import fmi_unit


def variable(component, name):
    return next(v for v in component.variables if v.name == name)


def outside(knob):
    return knob.upper + 1 if knob.upper is not None else knob.lower - 1


def test_the_fmu_variables_are_the_declarations():
    for component, knobs in ((SkiComponent, S.SHARED_KNOBS + S.SKI_KNOBS), (SledgeComponent, S.SHARED_KNOBS)):
        for knob in knobs:
            v = variable(component, knob.name)
            assert (v.causality, v.start, v.unit) == ("parameter", knob.default, fmi_unit(knob.unit)), knob.name
    assert variable(SkiComponent, "speed").variability == "tunable"
    # the snow wall's shear limit is the carved turn's (abstract 6.5), under the FMU's name
    assert (S.P_ULT.unit, S.P_ULT.reference) == (SHEAR_LIMIT.unit, SHEAR_LIMIT.reference)


@pytest.mark.parametrize("knob", S.SHARED_KNOBS + S.SKI_KNOBS, ids=lambda k: k.name)
def test_the_ski_fmu_refuses_a_parameter_outside_the_declared_range(knob):
    c = SkiComponent()
    c.set(knob.name, outside(knob))
    with pytest.raises(ComponentError, match=f"^Ski: parameter {knob.name} must ") as error:
        c.initialize()
    assert knob.requirement() in str(error.value)


@pytest.mark.parametrize("knob", S.SHARED_KNOBS, ids=lambda k: k.name)
def test_the_sledge_fmu_refuses_a_shared_parameter_outside_the_declared_range(knob):
    c = SledgeComponent()
    c.set(knob.name, outside(knob))
    with pytest.raises(ComponentError, match=f"^Sledge: parameter {knob.name} must ") as error:
        c.initialize()
    assert knob.requirement() in str(error.value)


def test_a_negative_tunable_speed_is_rejected_at_the_step():
    c = SkiComponent()
    c.initialize()
    c.set("speed", -1.0)
    with pytest.raises(StepRejected, match="tunable parameter speed must ") as error:
        c.step(0.0, 1e-3)
    assert S.SPEED.requirement() in str(error.value)


def test_the_sledge_fmu_refuses_an_edge_angle_outside_the_declared_range():
    from exudyn_models.dynamics.sledge import EDGE_ANGLE

    c = SledgeComponent()
    c.set("edge_angle", EDGE_ANGLE.upper)                   # (0, 90) deg: the end does not belong to it
    with pytest.raises(ComponentError, match="^Sledge: parameter edge_angle must ") as error:
        c.initialize()
    assert EDGE_ANGLE.requirement() in str(error.value) and EDGE_ANGLE.reference in str(error.value)


def test_the_table_in_the_docs_is_the_declarations():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "fmu.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- ski FMU parameters:.*?-->\n((?:\|.*\n)+)", text)
    assert block, "docs/fmu.md lacks the table of the ski FMU's parameters"
    assert block.group(1).strip() == S.knobs_table(), \
        "docs/fmu.md's table of the ski FMU's parameters is stale: paste knobs_table() there"
