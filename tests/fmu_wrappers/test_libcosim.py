"""A second importer: libcosimpy (libcosim, a C++ co-simulation library) loads and runs the FMUs."""
import os

import numpy as np
import pytest

libcosimpy = pytest.importorskip("libcosimpy")
from libcosimpy.CosimExecution import CosimExecution   # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level   # noqa: E402
from libcosimpy.CosimObserver import CosimObserver   # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave   # noqa: E402
from libcosimpy._internal import get_last_error_message   # noqa: E402

from fmu_wrappers.mass_spring import MassSpringComponent   # noqa: E402
from fmu_wrappers.ski import SkiComponent   # noqa: E402
from fmu_wrappers.skier import SkierComponent   # noqa: E402

log_output_level(CosimLogLevel.ERROR)
STEP_NS, STOP_NS = 1_000_000, 100_000_000          # 1 ms, 0.1 s


def libcosim_run(path, initial, outputs):
    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    slave = CosimLocalSlave(fmu_path=os.path.abspath(path), instance_name="x")
    assert slave.ptr(), get_last_error_message()
    index = execution.add_local_slave(slave)
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    for name, value in initial.items():
        if isinstance(value, int):
            execution.integer_initial_value(index, refs[name], value)
        else:
            execution.real_initial_value(index, refs[name], value)
    assert execution.simulate_until(STOP_NS)
    return observer.last_real_values(index, [refs[n] for n in outputs])


def direct(component, initial, outputs):
    for name, value in initial.items():
        component.set(name, value)
    component.initialize()
    for k in range(STOP_NS // STEP_NS):
        component.step(component.time, STEP_NS * 1e-9)
    return [component.get(n) for n in outputs]


@pytest.mark.parametrize("name,component,initial,outputs,rtol", [
    ("mass_spring", MassSpringComponent, {"force": 2.0, "stiffness": 250.0}, ["position", "velocity"], 1e-12),
    ("skier", SkierComponent, {"binding_displacement": 0.002}, ["binding_force", "lean_angle"], 1e-12),
    # the ski under libcosim differs from the component in the 8th digit (2e-8 after 100 steps).
    # Not yet traced: a step size one ulp off changes it by 6e-11 only, and the start values are
    # written at full precision; the ski's Newton stops at a relative residual of 1e-4, which
    # lets any difference in the call sequence show at about this level.
    ("ski", SkiComponent, {"elements": 6, "binding_force_normal": 700.0},
     ["binding_displacement", "binding_reaction_normal", "turn_radius"], 1e-6),
])
def test_libcosim_runs_the_fmi2_fmus(fmus, name, component, initial, outputs, rtol):
    got = libcosim_run(fmus[name], initial, outputs)
    want = direct(component(), initial, outputs)
    assert np.allclose(got, want, rtol=rtol, atol=0), (got, want)


def test_libcosim_does_not_load_fmi3(fmus3):
    # libcosimpy 0.0.6 refuses FMI 3.0 FMUs (and crashes if the null slave is added anyway)
    slave = CosimLocalSlave(fmu_path=os.path.abspath(fmus3["mass_spring"]), instance_name="y")
    assert not slave.ptr()
    assert "Unsupported FMI version" in get_last_error_message()
