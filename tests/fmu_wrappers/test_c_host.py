"""Every FMU we build runs in a host without Python: our own C program (c_host/fmu_host.c).

The host dlopens the FMU's binary, runs two simulations one after the other in one
process, each with two instances alive at once and stepped in turn, and prints every
output after initialization and after every step; the same
calls made through fmpy (in this Python process) give the reference.  The first
instance of each run is also fed bad calls (a step before initialization, a NaN input,
negative, zero and NaN steps): each must come back fmi2Error/fmi3Error with a log
message and change nothing, so the outputs still equal fmpy's.
"""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description

from fmu_wrappers.catalog import CATALOG

HERE = Path(__file__).parent / "c_host"
STEPS = 4
RUNS = 2
INSTANCES = ("a", "b")
TIMEOUT = 120          # s; a hang (the GIL deadlock) fails the test
ERROR = 3              # fmi2Error == fmi3Error
START = {"mass_spring": {"initial_position": 0.1, "force": 2.0}}
NAN_INPUT = {"mass_spring": "force", "skier": "speed", "ski": "binding_force_normal", "sledge": "push_force_x"}
BAD_CALLS = ("early_step", "nan_input", "negative_step", "zero_step", "nan_step", "second_initialization",
             "step_after_terminate")
KINDS = {"Real": "real", "Float64": "real", "Integer": "integer", "Int32": "integer", "Boolean": "boolean"}


def compiler():
    for name in ([os.environ["CC"]] if os.environ.get("CC") else []) + ["cc", "gcc", "clang"]:
        if shutil.which(name):
            return shutil.which(name)
    return None


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    cc = compiler()
    if cc is None:
        pytest.skip("no C compiler ($CC, cc, gcc or clang) on this machine: the C host cannot be compiled")
    from fmu_wrappers.host_layer import fmi_headers
    exe = tmp_path_factory.mktemp("c_host") / "fmu_host"
    subprocess.run([cc, "-std=c99", "-O1", "-Wall", "-I", str(fmi_headers()), "-o", str(exe),
                    str(HERE / "fmu_host.c"), "-ldl", "-lm", "-pthread"], check=True, capture_output=True, text=True)
    return exe


def plan_for(name, path, folder, threads=False):
    """The host's plan file text, the outputs it reads (name, kind) and the start values."""
    md = read_model_description(str(path))
    version = int(md.fmiVersion[0])
    identifier = md.coSimulation.modelIdentifier
    platform = "linux64" if version == 2 else "x86_64-linux"
    resources = (Path(folder) / "resources").as_uri() if version == 2 else str(Path(folder) / "resources") + "/"
    by_name = {v.name: v for v in md.modelVariables}
    outputs = [(v.name, KINDS[v.type], v.valueReference) for v in md.modelVariables
               if v.causality == "output" and v.type in KINDS]
    step = float(md.defaultExperiment.stepSize)
    lines = [f"fmi {version}", f"library {Path(folder) / 'binaries' / platform / (identifier + '.so')}",
             f"resources {resources}", f"token {md.guid}", f"runs {RUNS}", f"steps {STEPS}", f"step {step!r}",
             f"checks {by_name[NAN_INPUT[name]].valueReference}", f"threads {int(threads)}"]
    lines += [f"output {kind} {vr}" for _, kind, vr in outputs]
    start = START.get(name, {})
    for instance in INSTANCES:
        lines.append(f"instance {instance}")
        lines += [f"real {by_name[k].valueReference} {v!r}" for k, v in start.items()]
    return "\n".join(lines) + "\n", outputs, start, step, version


def fmpy_run(path, folder, outputs, start, step, version):
    """The same calls through fmpy: rows [t, outputs...] after initialization and every step."""
    md = read_model_description(str(path))
    kw = dict(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
              instanceName="reference")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if version == 2:
        from fmpy.fmi2 import FMU2Slave
        fmu = FMU2Slave(**kw)
        fmu.instantiate()
        fmu.setReal([vr[k] for k in start], list(start.values())) if start else None
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        getters = {"real": fmu.getReal, "integer": fmu.getInteger, "boolean": fmu.getBoolean}
    else:
        from fmpy.fmi3 import FMU3Slave
        fmu = FMU3Slave(**kw)
        fmu.instantiate()
        fmu.setFloat64([vr[k] for k in start], list(start.values())) if start else None
        fmu.enterInitializationMode(startTime=0.0)
        getters = {"real": fmu.getFloat64, "integer": fmu.getInt32, "boolean": fmu.getBoolean}
    fmu.exitInitializationMode()

    def row(t):
        return [t] + [float(getters[kind]([ref])[0]) for _, kind, ref in outputs]

    rows = [row(0.0)]
    for k in range(STEPS):
        fmu.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
        rows.append(row((k + 1) * step))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(rows)


def run_host(host, plan, tmp_path, **env_extra):
    (tmp_path / "plan.txt").write_text(plan)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_PRELOAD")}
    env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", **env_extra)
    try:
        return subprocess.run([str(host), str(tmp_path / "plan.txt")], capture_output=True, text=True,
                              timeout=TIMEOUT, env=env, cwd=tmp_path)
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"the C host hung (no answer in {TIMEOUT} s); it printed:\n{exc.stdout}\n{exc.stderr}")


def parse(stdout):
    out, checks, logs = {}, {}, []
    for line in stdout.splitlines():
        word, _, rest = line.partition(" ")
        if word == "out":
            run, instance, _step, *values = rest.split()
            out.setdefault((int(run), int(instance)), []).append([float(x) for x in values])
        elif word == "check":
            key, status = rest.split()
            checks.setdefault(key, []).append(int(status))
        elif word == "log":
            logs.append(rest)
    return {k: np.array(v) for k, v in out.items()}, checks, logs


def all_fmus(fmus, fmus3):
    return [(n, fmus[n]) for n in CATALOG] + [(n, fmus3[n]) for n in CATALOG]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", list(CATALOG))
def test_every_fmu_runs_in_a_c_host_like_in_fmpy(host, fmus, fmus3, name, version, tmp_path):
    path = (fmus if version == 2 else fmus3)[name]
    folder = extract(str(path), unzipdir=str(tmp_path / "fmu"))
    # the Exudyn FMUs with the snow callbacks also from threads other than the one that started Python
    plan, outputs, start, step, _ = plan_for(name, path, folder, threads=name in ("ski", "sledge"))
    done = run_host(host, plan, tmp_path)
    assert done.returncode == 0, f"{path.name}: exit {done.returncode}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    assert "done failures 0" in done.stdout
    runs, checks, logs = parse(done.stdout)
    reference = fmpy_run(path, folder, outputs, start, step, version)
    assert sorted(runs) == [(r, i) for r in range(RUNS) for i in range(len(INSTANCES))]
    for run, table in runs.items():
        assert table.shape == reference.shape, f"{path.name} run {run}"
        assert np.all(np.isfinite(table)), f"{path.name} run {run}: non-finite outputs"
        np.testing.assert_allclose(table, reference, rtol=1e-9, atol=0, err_msg=f"{path.name} run {run}")
    assert len(np.unique(reference[:, 1:], axis=0)) > 1, f"{path.name}: the outputs never change"
    # bad calls: refused with an error status and a message, in every run
    for key in BAD_CALLS:
        assert checks[key] == [ERROR] * RUNS, f"{path.name}: {key} -> {checks[key]}"
    refused = [entry for entry in logs if "the call is refused" in entry]
    assert len(refused) == len(BAD_CALLS) * RUNS, "\n".join(logs)
    assert any("not allowed when the FMU is instantiated" in e for e in refused)
    assert any("set to nan" in e or "is nan" in e for e in refused)
    assert any("must be positive and finite" in e for e in refused)
    assert any("EnterInitializationMode is not allowed when the FMU is step mode" in e for e in refused)
    assert any("DoStep is not allowed when the FMU is terminated" in e for e in refused)


@pytest.mark.parametrize("version", [2, 3])
def test_a_missing_python_runtime_is_named_through_the_logger(host, fmus, fmus3, version, tmp_path):
    path = (fmus if version == 2 else fmus3)["mass_spring"]
    folder = extract(str(path), unzipdir=str(tmp_path / "fmu"))
    plan, *_ = plan_for("mass_spring", path, folder)
    done = run_host(host, plan, tmp_path, SKISNOW_PYTHON_LIB=str(tmp_path / "no" / "libpython3.so"))
    assert done.returncode == 1, done.stdout + done.stderr
    assert "Instantiate" in done.stdout and "returned NULL" in done.stdout
    message = next(line for line in done.stdout.splitlines() if line.startswith("log "))
    assert "cannot load the Python library" in message and "SKISNOW_PYTHON_LIB" in message
    assert str(tmp_path / "no" / "libpython3.so") in message and "numpy" in message


def test_a_python_of_another_version_is_refused_with_a_message(host, fmus, tmp_path):
    path = fmus["mass_spring"]
    folder = Path(extract(str(path), unzipdir=str(tmp_path / "fmu")))
    record = folder / "resources" / "skisnow_python.txt"
    text = record.read_text()
    built = next(line.split("=", 1)[1] for line in text.splitlines() if line.startswith("version="))
    record.write_text(text.replace(f"version={built}\n", "version=3.99\n"))     # as if built by Python 3.99
    plan, *_ = plan_for("mass_spring", path, folder)
    done = run_host(host, plan, tmp_path)
    assert done.returncode == 1 and "returned NULL" in done.stdout, done.stdout + done.stderr
    message = next(line for line in done.stdout.splitlines() if line.startswith("log "))
    assert f"is Python {built}." in message and "this FMU needs Python 3.99" in message
    assert "SKISNOW_PYTHON_LIB" in message


def test_the_layer_is_compiled_once_per_process_and_again_when_its_source_changes(tmp_path, monkeypatch):
    # the layer does not depend on the model: every FMU of a build gets the same library; a changed
    # source (here a copy of the sources with one more line) is compiled anew
    import fmu_wrappers.host_layer as host_layer
    if compiler() is None:
        pytest.skip("no C compiler ($CC, cc, gcc or clang) on this machine")
    sources = tmp_path / "c_layer"
    shutil.copytree(host_layer.SOURCES, sources)
    monkeypatch.setattr(host_layer, "SOURCES", sources)
    monkeypatch.setattr(host_layer, "_COMPILED", {})
    calls = []
    run = subprocess.run
    monkeypatch.setattr(host_layer.subprocess, "run", lambda *a, **k: calls.append(a) or run(*a, **k))
    first = host_layer.compile_layer(2, tmp_path / "a.so").read_bytes()
    second = host_layer.compile_layer(2, tmp_path / "b.so").read_bytes()
    assert len(calls) == 1 and first == second
    host_layer.compile_layer(3, tmp_path / "c.so")
    assert len(calls) == 2
    with open(sources / "fmi2_layer.c", "a") as f:
        f.write("\nint skisnow_test_marker = 1;\n")
    changed = host_layer.compile_layer(2, tmp_path / "d.so").read_bytes()
    assert len(calls) == 3 and changed != first
