"""A co-simulation master on fmpy's low-level FMI API: Gauss-Seidel with extrapolation, iteration, rollback.

Algorithm (one macro step from ``t_n`` to ``t_{n+1} = t_n + H``):

1. If the step may have to be repeated (iteration, adaptive step, retry on a
   discarded step), save every slave's FMU state (``getFMUstate``).
2. Gauss-Seidel sweep: the slaves step one after another in ``order``.  A
   slave's input whose source has already stepped in this sweep takes the
   fresh source output; an input whose source comes later is extrapolated from
   the source's past outputs.  The value is held over the step (the FMUs do not
   interpolate inputs), and it is:

   * ``extrapolation="constant"``: the latest known value (``y_{n+1}`` if fresh,
     ``y_n`` if extrapolated) -- first order in ``H``;
   * ``extrapolation="linear"``: the step mean of the linear interpolant
     ``(y_n + y_{n+1})/2`` if fresh, or of the linear extrapolant through
     ``y_{n-1}, y_n`` (its value at ``t_n + H/2``) if not -- second order.
     After the slave's step its inputs are set to the inter-/extrapolant's
     end-of-step value before its outputs are read, so that outputs with
     direct feedthrough (a spring force on a moving base) are consistent at
     ``t_{n+1}``.

3. Optional iteration: restore all states to ``t_n`` and sweep again with every
   input computed from the latest outputs, until the inputs change by less than
   ``tolerance`` (absolute) or ``iterations`` extra sweeps are done.  With
   ``acceleration="iqn-ils"`` the values of sources that step later in the sweep
   come from the interface quasi-Newton update (:mod:`.coupling_acceleration`)
   instead of the latest outputs: it converges where plain iteration diverges.
   Before the first step the connected inputs are set from the sources'
   initial outputs (repeated until they settle, for outputs with direct
   feedthrough), so that the run starts from consistent coupling values.
4. The coupling defect of each connection: ``|u - (y_n + y_{n+1})/2|``, the held
   input ``u`` minus the step mean (trapezoidal) of the source's output.  It is
   what the coupling adds to the error of the input's integral over the step;
   the result reports it per step and as maximum and RMS.

A slave that discards a step (the FMU cannot take it) makes the master restore
all states to ``t_n`` and retry with half the step, down to ``min_step``; the
run goes on with the shorter step.
With ``step_control`` the communication step adapts to keep the largest
relative coupling defect below a tolerance (rejected steps are rolled back).
Errors end in ``MasterError`` carrying the FMU's log messages.

A slave may ask to end the run: FMI 2.0 ``fmi2DoStep`` returns ``fmi2Discard``
with ``fmi2GetBooleanStatus(fmi2Terminated)`` true (the step ends at
``fmi2LastSuccessfulTime``), FMI 3.0 ``fmi3DoStep`` sets ``terminateSimulation``
(the step ends at ``t_{n+1}``, or at ``lastSuccessfulTime`` on an early
return).  The step that asked is kept: the other slaves complete the same
step, the run ends at that time and ``CoSimResult.terminated`` says who asked
and when.  If the slave stopped inside the step, all slaves are rolled back
and the step is repeated up to the time where it stopped (without saved
states: a single slave keeps the shorter step; several slaves end at ``t_n``,
the last time they share).  An FMI 2.0 request that gains no time
(``fmi2LastSuccessfulTime`` = ``t_n``: pythonfmu reports every step its slave
refuses this way) is taken as a rejected step.

Real, Integer and Boolean variables (and the FMI 3.0 integer widths,
enumerations) are recorded and connectable; a connection needs the same type
at both ends.  Integer and Boolean inputs hold the latest known value of their
source over the step (no extrapolation, no gain) and have no coupling defect.
"""
from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

from .coupling_acceleration import ACCELERATIONS, InterfaceQuasiNewton

EXTRAPOLATIONS = ("constant", "linear")

# FMI 2.0 names of the FMI 3.0 types; recorded and connectable types (a connection needs equal types)
_SAME_AS = {"Real": "Float64", "Integer": "Int32"}
_INTEGERS = ("Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Enumeration")
_DTYPES = {"Float64": float, "Float32": float, "Boolean": bool, "UInt64": np.uint64,
           **{t: np.int64 for t in _INTEGERS if t != "UInt64"}}


def _type(variable) -> str:
    """The variable's type in FMI 3.0 words (Real -> Float64, Integer -> Int32)."""
    return _SAME_AS.get(variable.type, variable.type)


def _is_real(vtype: str) -> bool:
    return vtype in ("Float64", "Float32")


class MasterError(RuntimeError):
    """The co-simulation cannot go on; the message says which slave, when, and what it logged."""


@dataclass
class Slave:
    """One FMU instance: ``name`` is used in connections ("name.variable")."""

    name: str
    fmu: str | Path
    parameters: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """``target`` input := ``gain`` * ``source`` output (both "slave.variable", of the same type).

    Real, Integer or Boolean at both ends; ``gain`` only for Real (Integer and Boolean values pass as they are).
    """

    source: str
    target: str
    gain: float = 1.0

    def split(self) -> tuple[str, str, str, str]:
        for end in (self.source, self.target):
            if end.count(".") < 1:
                raise ValueError(f"connection end '{end}' must be 'slave.variable'")
        s, sv = self.source.split(".", 1)
        t, tv = self.target.split(".", 1)
        return s, sv, t, tv

    @property
    def label(self) -> str:
        return f"{self.source} -> {self.target}"


@dataclass
class StepControl:
    """Adapt the communication step to keep max(defect / scale) <= ``tolerance``.

    ``scale`` of a connection is max(|source output| seen so far, ``floor``).
    """

    initial: float
    min_step: float
    max_step: float
    tolerance: float = 1e-3
    floor: float = 1e-12


@dataclass(frozen=True)
class Termination:
    """A slave asked to end the run at ``time`` (s): FMI 2 ``fmi2Terminated``, FMI 3 ``terminateSimulation``."""

    slave: str
    time: float
    message: str = ""

    def __str__(self) -> str:
        said = f" (it logged: {self.message})" if self.message else ""
        return f"slave '{self.slave}' asked to end the run at t = {self.time:.9g} s{said}"


@dataclass
class CoSimResult:
    """Time series of every output (and held input) plus the coupling report.

    ``values``: "slave.variable" -> array (float, int64 or bool by the variable's type);
    ``coupling_defect``: Real connections only; ``terminated``/``stop_reason``: why the run ended.
    """

    time: np.ndarray
    values: dict[str, np.ndarray]
    step_sizes: np.ndarray
    coupling_defect: dict[str, np.ndarray]     # per accepted step
    sweeps: np.ndarray                          # Gauss-Seidel sweeps per accepted step
    iteration_converged: np.ndarray             # per step: inputs settled within the tolerance
    rejected: list[tuple[float, float, str]]    # (t, H, reason) of rolled-back steps
    messages: list[tuple[str, str, str]]        # (slave, status, message) logged by the FMUs
    extrapolation: str
    terminated: list[Termination] = field(default_factory=list)   # who asked to end the run, and when
    stop_reason: str = "reached the stop time"

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]

    def coupling_report(self) -> dict[str, dict[str, float]]:
        """Per connection: maximum and RMS coupling defect over the run."""
        report = {}
        for label, d in self.coupling_defect.items():
            report[label] = {"max": float(np.max(d)) if d.size else 0.0,
                             "rms": float(np.sqrt(np.mean(d ** 2))) if d.size else 0.0}
        return report

    def summary(self) -> str:
        steps = (f" (H from {self.step_sizes.min():.3g} to {self.step_sizes.max():.3g} s)"
                 if self.step_sizes.size else "")
        lines = [f"co-simulation: {self.time.size - 1} steps to t = {self.time[-1]:.6g} s{steps}, "
                 f"extrapolation {self.extrapolation}, {int(self.sweeps.sum())} sweeps, "
                 f"{len(self.rejected)} rejected steps; {self.stop_reason}"]
        if self.iteration_converged.size and not self.iteration_converged.all():
            lines.append(f"  iteration did not settle in {int((~self.iteration_converged).sum())} steps")
        for label, r in self.coupling_report().items():
            lines.append(f"  coupling defect {label}: max {r['max']:.3e}, rms {r['rms']:.3e}")
        return "\n".join(lines)


class _Instance:
    """One instantiated FMU (FMI 2.0 or 3.0) behind a small uniform interface."""

    def __init__(self, slave: Slave, md, unzip_dir: str, messages: list):
        self.name = slave.name
        self.md = md
        self.version = int(self.md.fmiVersion.split(".")[0])
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.can_save = bool(self.md.coSimulation.canGetAndSetFMUstate)   # fmpy's name in FMI 2 and 3
        self.messages = messages
        self.step_note = ""           # what the FMU logged about its last discarded or terminating step
        self._mark = 0                # messages before the current step
        kwargs = dict(guid=self.md.guid, unzipDirectory=unzip_dir,
                      modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=slave.name)
        if self.version == 2:
            from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                                   fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
            import fmpy
            self.fmu = FMU2Slave(**kwargs)
            self._callbacks = fmi2CallbackFunctions()
            self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log2)
            self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
            self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
            self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        else:
            from fmpy.fmi3 import FMU3Slave
            self.fmu = FMU3Slave(**kwargs)
            self.fmu.instantiate(loggingOn=True, logMessage=self._log3)

    # -- logging ------------------------------------------------------------------
    _LABELS = ["ok", "warning", "discard", "error", "fatal", "pending"]

    def _record(self, status: int, message: bytes) -> None:
        if len(self.messages) < 1000:
            text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
            self.messages.append((self.name, self._LABELS[status] if 0 <= status < 6 else str(status), text))

    def _log2(self, env, instance, status, category, message):
        self._record(status, message)

    def _log3(self, env, status, category, message):
        self._record(status, message)

    def last_errors(self, n: int = 3, since: int = 0) -> str:
        mine = [m for s, level, m in self.messages[since:] if s == self.name and level != "ok"]
        return "; ".join(mine[-n:]) if mine else "(no message logged)"

    def _said(self) -> str:
        """What the FMU logged (not "ok") during the current step, or ""."""
        mine = [m for s, level, m in self.messages[self._mark:] if s == self.name and level != "ok"]
        return "; ".join(mine[-3:])

    # -- values -------------------------------------------------------------------
    def var(self, name: str):
        if name not in self.variables:
            raise MasterError(f"slave '{self.name}' has no variable '{name}'")
        return self.variables[name]

    def _accessor(self, verb: str, vtype: str):
        if self.version == 2:
            suffix = {"Float64": "Real", "Int32": "Integer", "Enumeration": "Integer"}.get(vtype, vtype)
        else:
            suffix = "Int64" if vtype == "Enumeration" else vtype
        return getattr(self.fmu, verb + suffix)

    def get(self, vtype: str, refs: list[int]) -> list:
        """Values of the variables ``refs``, all of type ``vtype`` (FMI 3.0 words)."""
        if not refs:
            return []
        values = self._accessor("get", vtype)(refs)
        cast = float if _is_real(vtype) else (bool if vtype == "Boolean" else int)
        return [cast(v) for v in values]

    def set(self, vtype: str, refs: list[int], values) -> None:
        if refs:
            cast = float if _is_real(vtype) else (bool if vtype == "Boolean" else int)
            self._accessor("set", vtype)(refs, [cast(v) for v in values])

    def set_parameter(self, name: str, value) -> None:
        v = self.var(name)
        if v.causality not in ("parameter", "input"):
            raise MasterError(f"'{self.name}.{name}' is a {v.causality} and cannot be set")
        if v.type == "String":
            self.fmu.setString([v.valueReference], [str(value)])
        else:
            self.set(_type(v), [v.valueReference], [value])

    # -- life cycle -----------------------------------------------------------------
    def initialize(self, start_time: float, stop_time: float) -> None:
        if self.version == 2:
            self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        self.fmu.exitInitializationMode()

    def do_step(self, t: float, h: float) -> float | None:
        """Take the step: the time reached, or None if the FMU discarded it; ``MasterError`` on error.

        ``asks_to_end`` is set when the FMU asks to end the run; the time returned is then where it stopped.
        """
        self.asks_to_end = False
        self._mark = len(self.messages)
        try:
            if self.version == 2:
                self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                return t + h
            return self._do_step3(t, h)
        except FMICallException as exc:
            if exc.status == 2:
                self.step_note = self._said()
                reached = self._terminated2(t, h) if self.version == 2 else None
                if reached is None:
                    self.step_note = self.step_note or "(no message logged)"
                return reached
            raise MasterError(f"slave '{self.name}' failed at t = {t:.9g} s: {exc}; "
                              f"it logged: {self.last_errors(since=self._mark)}") from None

    def _terminated2(self, t: float, h: float) -> float | None:
        """After fmi2Discard: the time reached if the FMU asks to terminate (fmi2Terminated), else None."""
        from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated
        try:
            if not self.fmu.getBooleanStatus(fmi2Terminated):
                return None
        except FMICallException:          # the FMU offers no status: a plain rejected step
            return None
        try:
            reached = float(self.fmu.getRealStatus(fmi2LastSuccessfulTime))
        except FMICallException:
            reached = t + h               # it does not say where it stopped: the step's end
        reached = min(reached, t + h)
        if reached <= t or _close(reached, t, h):
            # no progress: pythonfmu reports every step its slave refuses this way; a rejected step
            self.step_note = ((self.step_note or "(no message logged)")
                              + " (fmi2Terminated without progress: taken as a rejected step)")
            return None
        self.asks_to_end = True
        return reached

    def _do_step3(self, t: float, h: float) -> float | None:
        """fmi3DoStep called directly, so that terminateSimulation is also read on fmi3Discard."""
        from ctypes import byref
        from fmpy.fmi3 import fmi3Boolean, fmi3Float64
        event, terminate, early, last = fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()
        status = self.fmu.dll.fmi3DoStep(self.fmu.component, fmi3Float64(t), fmi3Float64(h), fmi3Boolean(True),
                                         byref(event), byref(terminate), byref(early), byref(last))
        if status > 2:
            raise FMICallException("fmi3DoStep", status)
        reached = min(float(last.value), t + h) if early.value else t + h
        if terminate.value:
            self.asks_to_end = True
            self.step_note = self._said()
            return reached
        if status == 2:
            self.step_note = self._said() or "(no message logged)"
            return None
        if early.value:
            raise MasterError(f"slave '{self.name}' returned early from the step at t = {t:.9g} s "
                              f"(to {reached:.9g} s) although early return was not allowed")
        return reached

    def save(self):
        return self.fmu.getFMUstate() if self.version == 2 else self.fmu.getFMUState()

    def restore(self, state) -> None:
        (self.fmu.setFMUstate if self.version == 2 else self.fmu.setFMUState)(state)

    def free_state(self, state) -> None:
        (self.fmu.freeFMUstate if self.version == 2 else self.fmu.freeFMUState)(state)

    def close(self) -> None:
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def _describe(slave: Slave):
    """The slave's model description; ``MasterError`` if it is no FMI 2.0/3.0 co-simulation FMU."""
    md = read_model_description(str(slave.fmu))
    if md.coSimulation is None:
        raise MasterError(f"{slave.fmu} is not a co-simulation FMU")
    if md.fmiVersion.split(".")[0] not in ("2", "3"):
        raise MasterError(f"{slave.fmu}: FMI {md.fmiVersion} is not supported")
    return md


@dataclass(frozen=True)
class _Link:
    """A connection resolved against the model descriptions: value references and the common type."""

    label: str
    source: str
    source_ref: int
    target: str
    target_ref: int
    vtype: str
    gain: float


def _resolve(connection: Connection, mds: dict) -> _Link:
    """Check both ends exist and have the same type; ``MasterError`` naming both variables if not."""
    s, sv, t, tv = connection.split()
    ends = []
    for slave, name in ((s, sv), (t, tv)):
        variables = {v.name: v for v in mds[slave].modelVariables}
        if name not in variables:
            raise MasterError(f"slave '{slave}' has no variable '{name}'")
        v = variables[name]
        if (v.type not in ("Real", "Integer", "Boolean") and v.type not in _DTYPES) or getattr(v, "dimensions", None):
            raise MasterError(f"connection {connection.label}: '{slave}.{name}' is {v.type}"
                              f"{' array' if getattr(v, 'dimensions', None) else ''}; connections need "
                              f"scalar Real, Integer or Boolean variables")
        ends.append(v)
    a, b = ends
    if _type(a) != _type(b):
        raise MasterError(f"connection {connection.label}: '{connection.source}' is {a.type} but "
                          f"'{connection.target}' is {b.type}; connect Real to Real, Integer to Integer, "
                          f"Boolean to Boolean")
    if not _is_real(_type(a)) and connection.gain != 1.0:
        raise MasterError(f"connection {connection.label}: a gain ({connection.gain}) needs Real variables, "
                          f"'{connection.source}' is {a.type}")
    return _Link(connection.label, s, a.valueReference, t, b.valueReference, _type(a), connection.gain)


def _recorded(md) -> list:
    """Scalar inputs and outputs of a recordable type, in model-description order."""
    return [v for v in md.modelVariables if v.causality in ("output", "input") and _type(v) in _DTYPES
            and not getattr(v, "dimensions", None)]


def _put(instance: _Instance, links: list[_Link], values) -> None:
    """Set the targets of ``links`` (all on ``instance``) to ``values``, one call per type."""
    by_type: dict[str, tuple[list, list]] = {}
    for link, value in zip(links, values):
        refs, vals = by_type.setdefault(link.vtype, ([], []))
        refs.append(link.target_ref)
        vals.append(value)
    for vtype, (refs, vals) in by_type.items():
        instance.set(vtype, refs, vals)


def _close(reached: float, end: float, h: float) -> bool:
    """The time an FMU reports is the step's end, up to rounding."""
    return abs(reached - end) <= max(1e-6 * h, 4 * np.finfo(float).eps * abs(end))


@dataclass
class _Outcome:
    """What a macro step gave: ``kind`` is "done", "discard" (by ``slave``) or "partial" (``slave`` asked
    to end the run at ``reached``, inside the step)."""

    kind: str
    slave: str = ""
    reached: float = math.nan
    y_new: np.ndarray | None = None
    u_used: np.ndarray | None = None
    d_new: list | None = None
    sweeps: int = 0
    settled: bool = True
    ended: list = field(default_factory=list)     # (slave, time) of slaves that asked to end at the step's end


class CoSimulation:
    """Couple FMUs: ``slaves`` (stepped in ``order``, default as given) and ``connections``."""

    def __init__(self, slaves: list[Slave], connections: list[Connection], order: list[str] | None = None):
        names = [s.name for s in slaves]
        if len(set(names)) != len(names):
            raise ValueError("slave names must be unique")
        self.slaves = {s.name: s for s in slaves}
        self.order = list(order or names)
        if sorted(self.order) != sorted(names):
            raise ValueError(f"order {self.order} must list each slave once: {names}")
        self.connections = list(connections)
        for c in self.connections:
            s, _, t, _ = c.split()
            for end in (s, t):
                if end not in self.slaves:
                    raise ValueError(f"connection {c.label}: no slave named '{end}'")
        targets = [c.target for c in self.connections]
        if len(set(targets)) != len(targets):
            raise ValueError("each input may be connected once")

    # ------------------------------------------------------------------------------
    def run(self, stop_time: float, step: float | np.ndarray | StepControl = 1e-3, start_time: float = 0.0,
            extrapolation: str = "constant", iterations: int = 0, tolerance: float = 1e-10,
            min_step: float | None = None, retry_on_discard: bool = True, progress=None,
            acceleration: str = "none") -> CoSimResult:
        """Run from ``start_time`` to ``stop_time`` (or until a slave asks to end the run).

        ``step``: a constant communication step (s), an increasing array of
        communication points (variable step), or a ``StepControl``.
        ``acceleration``: how the sweeps of an iterated step update the values of sources not
        yet stepped: "none" (their latest outputs) or "iqn-ils" (interface quasi-Newton,
        :mod:`.coupling_acceleration`).
        """
        if extrapolation not in EXTRAPOLATIONS:
            raise ValueError(f"extrapolation must be one of {EXTRAPOLATIONS}, got '{extrapolation}'")
        if acceleration not in ACCELERATIONS:
            raise ValueError(f"acceleration must be one of {ACCELERATIONS}, got '{acceleration}'")
        if not stop_time > start_time:
            raise ValueError(f"stop_time ({stop_time}) must be after start_time ({start_time})")
        if iterations < 0:
            raise ValueError("iterations must be >= 0")
        points = None
        control = step if isinstance(step, StepControl) else None
        if control is None and np.ndim(step) == 1:
            points = np.asarray(step, dtype=float)
            if points.size < 2 or np.any(np.diff(points) <= 0) or abs(points[0] - start_time) > 1e-12:
                raise ValueError("communication points must increase and start at start_time")
            stop_time = float(points[-1])
        elif control is None and not (float(step) > 0):
            raise ValueError(f"communication step must be > 0 s, got {step!r}")
        h_nominal = control.initial if control else (float(step) if points is None else None)
        min_step = control.min_step if control else (min_step if min_step is not None else
                                                      (h_nominal or np.min(np.diff(points))) / 64)

        messages: list = []
        dirs: dict[str, str] = {}
        instances: dict[str, _Instance] = {}
        try:
            files, mds = {}, {}
            for name in self.order:
                slave = self.slaves[name]
                files[name] = str(Path(slave.fmu).resolve())
                if not Path(files[name]).is_file():
                    raise FileNotFoundError(f"FMU of slave '{name}' not found: {slave.fmu}")
                mds[name] = _describe(slave)
            links = [_resolve(c, mds) for c in self.connections]      # before any FMU is loaded
            for name in self.order:
                if files[name] not in dirs:
                    dirs[files[name]] = extract(files[name])
                instances[name] = _Instance(self.slaves[name], mds[name], dirs[files[name]], messages)
            return self._run(instances, links, messages, start_time, stop_time, points, h_nominal, control,
                             extrapolation, iterations, tolerance, min_step, retry_on_discard, progress,
                             acceleration)
        finally:
            for inst in instances.values():
                try:
                    inst.close()
                except Exception:
                    pass
            for d in dirs.values():
                shutil.rmtree(d, ignore_errors=True)

    # ------------------------------------------------------------------------------
    def _run(self, inst, links, messages, t0, t_end, points, h_nominal, control, extrapolation, iterations,
             tolerance, min_step, retry_on_discard, progress, acceleration="none") -> CoSimResult:
        real = [k for k in links if _is_real(k.vtype)]
        discrete = [k for k in links if not _is_real(k.vtype)]
        gains = np.array([k.gain for k in real])
        record = {name: _recorded(i.md) for name, i in inst.items()}
        groups = {}                       # slave -> type -> (positions in record, value references)
        for name, variables in record.items():
            groups[name] = {}
            for pos, v in enumerate(variables):
                where, refs = groups[name].setdefault(_type(v), ([], []))
                where.append(pos)
                refs.append(v.valueReference)

        for name, i in inst.items():
            for pname, value in self.slaves[name].parameters.items():
                i.set_parameter(pname, value)
            i.initialize(t0, t_end)

        def read_sources() -> np.ndarray:
            return np.array([inst[k.source].get(k.vtype, [k.source_ref])[0] for k in real], dtype=float)

        def read_discrete() -> list:
            return [inst[k.source].get(k.vtype, [k.source_ref])[0] for k in discrete]

        def snapshot() -> dict[str, list]:
            rows = {}
            for name in self.order:
                row = [None] * len(record[name])
                for vtype, (where, refs) in groups[name].items():
                    for pos, value in zip(where, inst[name].get(vtype, refs)):
                        row[pos] = value
                rows[name] = row
            return rows

        # consistent start: pass outputs to connected inputs until they settle (direct feedthrough)
        y_now, d_now = read_sources(), read_discrete()
        for _ in range(2 * len(self.order) + 1):
            for name in self.order:
                idx = [k for k, c in enumerate(real) if c.target == name]
                _put(inst[name], [real[k] for k in idx], [gains[k] * y_now[k] for k in idx])
                jdx = [k for k, c in enumerate(discrete) if c.target == name]
                _put(inst[name], [discrete[k] for k in jdx], [d_now[k] for k in jdx])
            y_next, d_next = read_sources(), read_discrete()
            settled_start = np.max(np.abs(y_next - y_now), initial=0.0) <= tolerance and d_next == d_now
            y_now, d_now = y_next, d_next
            if settled_start:
                break
        y_prev, t_prev = None, None     # y_{n-1}, t_{n-1}
        need_states = iterations > 0 or control is not None or retry_on_discard
        if need_states:
            missing = [n for n, i in inst.items() if not i.can_save]
            if missing and (iterations > 0 or control is not None):
                raise MasterError(f"iteration and step control need canGetAndSetFMUstate; "
                                  f"not offered by {', '.join(missing)}")
            need_states = not missing

        times, steps, sweeps_used, settled, rejected = [t0], [], [], [], []
        series = [snapshot()]
        defects = []
        t, n_points, h = t0, 0, h_nominal
        scale = np.maximum(np.abs(y_now), control.floor if control else 0.0)
        last_report = 0.0
        forced = None                   # the step up to where a slave stopped, to be repeated
        terminated, stop_reason = [], "reached the stop time"

        while t < t_end - 1e-12 * max(1.0, abs(t_end)):
            h_try = points[n_points + 1] - t if points is not None else (forced if forced is not None else h)
            forced = None
            if t + h_try * (1.0 + 1e-9) > t_end:
                h_try = t_end - t         # land on the stop time
            saved = {n: i.save() for n, i in inst.items()} if need_states else None
            try:
                out = self._macro_step(inst, real, discrete, gains, t, h_try, y_now, d_now, y_prev, t_prev,
                                       extrapolation, iterations, tolerance, saved, acceleration)
                if out.kind == "discard":
                    reason = f"{out.slave}: {inst[out.slave].step_note}"
                    if not need_states or not retry_on_discard or h_try / 2 < min_step:
                        raise MasterError(f"a slave could not take the step from t = {t:.9g} s with H = "
                                          f"{h_try:.3g} s (smallest allowed {min_step:.3g} s); logged: {reason}")
                    self._restore(inst, saved)
                    rejected.append((t, h_try, f"discarded: {reason}"))
                    h = h_try / 2
                    if points is not None:
                        points = np.insert(points, n_points + 1, t + h)
                    continue
                if out.kind == "partial":
                    term = Termination(out.slave, out.reached, inst[out.slave].step_note)
                    if out.reached <= t or _close(out.reached, t, h_try):
                        terminated, stop_reason = [term], f"{term}; the run ends at t = {t:.9g} s"
                        break
                    if saved:             # roll back and repeat the step up to where the slave stopped
                        self._restore(inst, saved)
                        rejected.append((t, h_try, f"{term}, inside the step: repeated up to that time"))
                        forced = out.reached - t
                        if points is not None:
                            points = np.insert(points, n_points + 1, out.reached)
                        continue
                    if len(inst) > 1:
                        terminated = [term]
                        stop_reason = (f"{term}, inside the step from t = {t:.9g} s; the run ends at t = {t:.9g} s, "
                                       f"the last time all slaves share (states are not saved: retry_on_discard "
                                       f"is off or a slave lacks canGetAndSetFMUstate)")
                        break
                    h_try = out.reached - t     # a single slave keeps the shorter step
                    out.ended = [(out.slave, out.reached)]
                y_new, u_used = out.y_new, out.u_used
                defect = np.abs(u_used - gains * 0.5 * (y_now + y_new))
                if control is not None:
                    scale = np.maximum(scale, np.abs(y_new))
                    ratio = float(np.max(defect / np.maximum(np.abs(gains) * scale, control.floor), initial=0.0))
                    if ratio > control.tolerance and h_try > control.min_step * (1 + 1e-12):
                        self._restore(inst, saved)
                        rejected.append((t, h_try, f"coupling defect {ratio:.3g} > {control.tolerance:.3g}"))
                        h = max(control.min_step, h_try * max(0.2, 0.9 * control.tolerance / ratio))
                        continue
                    grow = 2.0 if ratio == 0 else min(2.0, max(0.5, 0.9 * control.tolerance / ratio))
                    h = min(control.max_step, max(control.min_step, h_try * grow))
            finally:
                if saved:
                    for n, state in saved.items():
                        inst[n].free_state(state)
            y_prev, t_prev, y_now, d_now = y_now, t, y_new, out.d_new
            t = t + h_try
            if out.ended:                 # the step that asked is kept; the run ends at its time
                terminated = [Termination(n, reached, inst[n].step_note) for n, reached in out.ended]
                stop_reason = "; ".join(str(term) for term in terminated)
                t = terminated[0].time
            if points is not None:
                n_points += 1
            times.append(t)
            steps.append(h_try)
            sweeps_used.append(out.sweeps)
            settled.append(out.settled)
            defects.append(defect)
            series.append(snapshot())
            if progress and (t - last_report >= 0.1 * (t_end - t0) or t >= t_end or terminated):
                progress(f"co-simulation t = {t:.4g} / {t_end:.4g} s")
                last_report = t
            if terminated:
                break

        values = {}
        for name in self.order:
            for pos, var in enumerate(record[name]):
                values[f"{name}.{var.name}"] = np.array([row[name][pos] for row in series],
                                                        dtype=_DTYPES[_type(var)])
        d = np.zeros((len(defects), len(real)))
        if defects:
            d[:] = defects
        return CoSimResult(time=np.array(times), values=values, step_sizes=np.array(steps, dtype=float),
                           coupling_defect={c.label: d[:, k] for k, c in enumerate(real)},
                           sweeps=np.array(sweeps_used, dtype=int), iteration_converged=np.array(settled, bool),
                           rejected=rejected, messages=messages, extrapolation=extrapolation,
                           terminated=terminated, stop_reason=stop_reason)

    @staticmethod
    def _restore(inst, saved) -> None:
        for n, state in saved.items():
            inst[n].restore(state)

    def _macro_step(self, inst, real, discrete, gains, t, h, y_now, d_now, y_prev, t_prev,
                    extrapolation, iterations, tolerance, saved, acceleration="none") -> _Outcome:
        """One macro step with up to ``1 + iterations`` sweeps."""
        n = len(real)
        y_new = np.full(n, np.nan)
        y_guess = np.full(n, np.nan)      # end-of-step outputs assumed for sources not yet stepped
        u_used = np.full(n, np.nan)
        d_new, d_used = list(d_now), None
        if extrapolation == "linear" and y_prev is not None:
            slope = (y_now - y_prev) / (t - t_prev)
        else:
            slope = np.zeros(n)
        rank = {name: i for i, name in enumerate(self.order)}
        cut = np.array([rank[c.source] >= rank[c.target] for c in real], dtype=bool)
        quasi_newton = None
        ok = iterations == 0
        for sweep in range(1 + iterations):
            if sweep > 0:
                self._restore(inst, saved)
                if acceleration == "iqn-ils" and cut.any():
                    if quasi_newton is None:
                        quasi_newton = InterfaceQuasiNewton(np.maximum(np.abs(y_now[cut]), np.abs(y_new[cut])))
                    assumed = y_guess[cut] if sweep > 1 else (y_now + slope * h)[cut]
                    y_guess = y_new.copy()
                    y_guess[cut] = quasi_newton.next(assumed, y_new[cut])
                else:
                    y_guess = y_new.copy()
            fresh = np.zeros(n, dtype=bool)
            fresh_d = [False] * len(discrete)
            u_sweep = np.full(n, np.nan)
            d_sweep = [None] * len(discrete)
            ended = []
            for name in self.order:
                idx = [k for k, c in enumerate(real) if c.target == name]
                known = {k: bool(fresh[k] or sweep > 0) for k in idx}
                end_value = {k: (y_new[k] if fresh[k] else y_guess[k]) for k in idx if known[k]}
                for k in idx:
                    if extrapolation == "constant":
                        base = end_value[k] if known[k] else y_now[k]
                    else:   # step mean of the linear inter-/extrapolant
                        base = 0.5 * (y_now[k] + end_value[k]) if known[k] else y_now[k] + slope[k] * (0.5 * h)
                    u_sweep[k] = gains[k] * base
                _put(inst[name], [real[k] for k in idx], [u_sweep[k] for k in idx])
                jdx = [k for k, c in enumerate(discrete) if c.target == name]
                for k in jdx:             # held: the latest known value of the source
                    d_sweep[k] = d_new[k] if (fresh_d[k] or sweep > 0) else d_now[k]
                _put(inst[name], [discrete[k] for k in jdx], [d_sweep[k] for k in jdx])
                reached = inst[name].do_step(t, h)
                if reached is None:
                    return _Outcome("discard", slave=name)
                if extrapolation == "linear" and idx:
                    # outputs with direct feedthrough must see the inputs' end-of-step values
                    end = [gains[k] * (end_value[k] if known[k] else y_now[k] + slope[k] * h) for k in idx]
                    _put(inst[name], [real[k] for k in idx], end)
                for k, c in enumerate(real):
                    if c.source == name:
                        y_new[k] = inst[name].get(c.vtype, [c.source_ref])[0]
                        fresh[k] = True
                for k, c in enumerate(discrete):
                    if c.source == name:
                        d_new[k] = inst[name].get(c.vtype, [c.source_ref])[0]
                        fresh_d[k] = True
                if inst[name].asks_to_end:
                    if not _close(reached, t + h, h):
                        return _Outcome("partial", slave=name, reached=reached, y_new=y_new, u_used=u_sweep,
                                        d_new=d_new, sweeps=sweep + 1, settled=iterations == 0)
                    ended.append((name, reached))
            change = np.max(np.abs(u_sweep - u_used), initial=0.0) if sweep > 0 else np.inf
            if sweep > 0 and d_sweep != d_used:
                change = np.inf
            u_used, d_used = u_sweep, d_sweep
            if sweep > 0 and change <= tolerance:
                ok = True
                break
        else:
            if iterations > 0:
                # the last sweep's inputs vs what the latest outputs ask for
                final = gains * (y_new if extrapolation == "constant" else 0.5 * (y_now + y_new))
                wanted = [d_new[k] for k in range(len(discrete))]
                ok = bool(np.max(np.abs(final - u_used), initial=0.0) <= tolerance and wanted == d_used)
        return _Outcome("done", y_new=y_new, u_used=u_used, d_new=d_new, sweeps=sweep + 1, settled=ok, ended=ended)
