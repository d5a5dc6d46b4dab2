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
   ``tolerance`` (absolute) or ``iterations`` extra sweeps are done.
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
"""
from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

EXTRAPOLATIONS = ("constant", "linear")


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
    """``target`` input := ``gain`` * ``source`` output (both "slave.variable", real-valued)."""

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


@dataclass
class CoSimResult:
    """Time series of every output (and held input) plus the coupling report."""

    time: np.ndarray
    values: dict[str, np.ndarray]
    step_sizes: np.ndarray
    coupling_defect: dict[str, np.ndarray]     # per accepted step
    sweeps: np.ndarray                          # Gauss-Seidel sweeps per accepted step
    iteration_converged: np.ndarray             # per step: inputs settled within the tolerance
    rejected: list[tuple[float, float, str]]    # (t, H, reason) of rolled-back steps
    messages: list[tuple[str, str, str]]        # (slave, status, message) logged by the FMUs
    extrapolation: str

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
        lines = [f"co-simulation: {self.time.size - 1} steps to t = {self.time[-1]:.6g} s "
                 f"(H from {self.step_sizes.min():.3g} to {self.step_sizes.max():.3g} s), "
                 f"extrapolation {self.extrapolation}, {int(self.sweeps.sum())} sweeps, "
                 f"{len(self.rejected)} rejected steps"]
        if self.iteration_converged.size and not self.iteration_converged.all():
            lines.append(f"  iteration did not settle in {int((~self.iteration_converged).sum())} steps")
        for label, r in self.coupling_report().items():
            lines.append(f"  coupling defect {label}: max {r['max']:.3e}, rms {r['rms']:.3e}")
        return "\n".join(lines)


class _Instance:
    """One instantiated FMU (FMI 2.0 or 3.0) behind a small uniform interface."""

    def __init__(self, slave: Slave, unzip_dir: str, messages: list):
        self.name = slave.name
        self.md = read_model_description(str(slave.fmu))
        if self.md.coSimulation is None:
            raise MasterError(f"{slave.fmu} is not a co-simulation FMU")
        self.version = int(self.md.fmiVersion.split(".")[0])
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.can_save = bool(self.md.coSimulation.canGetAndSetFMUstate)   # fmpy's name in FMI 2 and 3
        self.messages = messages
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
        elif self.version == 3:
            from fmpy.fmi3 import FMU3Slave
            self.fmu = FMU3Slave(**kwargs)
            self.fmu.instantiate(loggingOn=True, logMessage=self._log3)
        else:
            raise MasterError(f"{slave.fmu}: FMI {self.md.fmiVersion} is not supported")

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

    def last_errors(self, n: int = 3) -> str:
        mine = [m for s, level, m in self.messages if s == self.name and level != "ok"]
        return "; ".join(mine[-n:]) if mine else "(no message logged)"

    # -- values -------------------------------------------------------------------
    def var(self, name: str):
        if name not in self.variables:
            raise MasterError(f"slave '{self.name}' has no variable '{name}'")
        return self.variables[name]

    def real_refs(self, names: list[str]) -> list[int]:
        refs = []
        for n in names:
            v = self.var(n)
            if v.type not in ("Real", "Float64"):
                raise MasterError(f"'{self.name}.{n}' is {v.type}; connections need real variables")
            refs.append(v.valueReference)
        return refs

    def get_real(self, refs: list[int]) -> np.ndarray:
        if not refs:
            return np.zeros(0)
        get = self.fmu.getReal if self.version == 2 else self.fmu.getFloat64
        return np.array(get(refs), dtype=float)

    def set_real(self, refs: list[int], values) -> None:
        if refs:
            (self.fmu.setReal if self.version == 2 else self.fmu.setFloat64)(refs, [float(x) for x in values])

    def set_parameter(self, name: str, value) -> None:
        v = self.var(name)
        if v.causality not in ("parameter", "input"):
            raise MasterError(f"'{self.name}.{name}' is a {v.causality} and cannot be set")
        ref = [v.valueReference]
        kind = v.type
        if kind in ("Real", "Float64"):
            self.set_real(ref, [value])
        elif kind == "String":
            self.fmu.setString(ref, [str(value)])
        elif kind == "Boolean":
            self.fmu.setBoolean(ref, [bool(value)])
        else:
            (self.fmu.setInteger if self.version == 2 else self.fmu.setInt32)(ref, [int(value)])

    # -- life cycle -----------------------------------------------------------------
    def initialize(self, start_time: float, stop_time: float) -> None:
        if self.version == 2:
            self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        self.fmu.exitInitializationMode()

    def do_step(self, t: float, h: float) -> bool:
        """True if the step was taken, False if the FMU discarded it; ``MasterError`` on error."""
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            return True
        except FMICallException as exc:
            if exc.status == 2:
                return False
            raise MasterError(f"slave '{self.name}' failed at t = {t:.9g} s: {exc}; "
                              f"it logged: {self.last_errors()}") from None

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
            min_step: float | None = None, retry_on_discard: bool = True, progress=None) -> CoSimResult:
        """Run from ``start_time`` to ``stop_time``.

        ``step``: a constant communication step (s), an increasing array of
        communication points (variable step), or a ``StepControl``.
        """
        if extrapolation not in EXTRAPOLATIONS:
            raise ValueError(f"extrapolation must be one of {EXTRAPOLATIONS}, got '{extrapolation}'")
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
            for name in self.order:
                slave = self.slaves[name]
                key = str(Path(slave.fmu).resolve())
                if not Path(key).is_file():
                    raise FileNotFoundError(f"FMU of slave '{name}' not found: {slave.fmu}")
                if key not in dirs:
                    dirs[key] = extract(key)
                instances[name] = _Instance(slave, dirs[key], messages)
            return self._run(instances, messages, start_time, stop_time, points, h_nominal, control,
                             extrapolation, iterations, tolerance, min_step, retry_on_discard, progress)
        finally:
            for inst in instances.values():
                try:
                    inst.close()
                except Exception:
                    pass
            for d in dirs.values():
                shutil.rmtree(d, ignore_errors=True)

    # ------------------------------------------------------------------------------
    def _run(self, inst, messages, t0, t_end, points, h_nominal, control, extrapolation, iterations,
             tolerance, min_step, retry_on_discard, progress) -> CoSimResult:
        conns = [c.split() for c in self.connections]
        gains = np.array([c.gain for c in self.connections])
        # value references
        src_ref = [inst[s].real_refs([sv])[0] for s, sv, _, _ in conns]
        dst_ref = [inst[t].real_refs([tv])[0] for _, _, t, tv in conns]
        record = {name: [v.name for v in i.md.modelVariables
                         if v.causality in ("output", "input") and v.type in ("Real", "Float64")]
                  for name, i in inst.items()}
        record_refs = {name: i.real_refs(record[name]) for name, i in inst.items()}

        for name, i in inst.items():
            for pname, value in self.slaves[name].parameters.items():
                i.set_parameter(pname, value)
            i.initialize(t0, t_end)

        def read_sources() -> np.ndarray:
            return np.array([inst[s].get_real([r])[0] for (s, _, _, _), r in zip(conns, src_ref)])

        def snapshot() -> dict[str, np.ndarray]:
            return {name: inst[name].get_real(record_refs[name]) for name in self.order}

        # consistent start: pass outputs to connected inputs until they settle (direct feedthrough)
        y_now = read_sources()
        for _ in range(2 * len(self.order) + 1):
            for name in self.order:
                idx = [k for k, c in enumerate(conns) if c[2] == name]
                inst[name].set_real([dst_ref[k] for k in idx], [gains[k] * y_now[k] for k in idx])
            y_next = read_sources()
            settled_start = np.max(np.abs(y_next - y_now), initial=0.0) <= tolerance
            y_now = y_next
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

        while t < t_end - 1e-12 * max(1.0, abs(t_end)):
            h_try = points[n_points + 1] - t if points is not None else h
            if t + h_try * (1.0 + 1e-9) > t_end:
                h_try = t_end - t         # land on the stop time
            saved = {n: i.save() for n, i in inst.items()} if need_states else None
            try:
                outcome = self._macro_step(inst, conns, gains, src_ref, dst_ref, t, h_try, y_now,
                                           y_prev, t_prev, extrapolation, iterations, tolerance, saved)
                if outcome is None:       # a slave discarded the step
                    reason = "; ".join(f"{n}: {inst[n].last_errors(1)}" for n in self.order)
                    if not need_states or not retry_on_discard or h_try / 2 < min_step:
                        raise MasterError(f"a slave could not take the step from t = {t:.9g} s with H = "
                                          f"{h_try:.3g} s (smallest allowed {min_step:.3g} s); logged: {reason}")
                    self._restore(inst, saved)
                    rejected.append((t, h_try, f"discarded: {reason}"))
                    h = h_try / 2
                    if points is not None:
                        points = np.insert(points, n_points + 1, t + h)
                    continue
                y_new, u_used, n_sweeps, ok = outcome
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
            y_prev, t_prev, y_now = y_now, t, y_new
            t = t + h_try
            if points is not None:
                n_points += 1
            times.append(t)
            steps.append(h_try)
            sweeps_used.append(n_sweeps)
            settled.append(ok)
            defects.append(defect)
            series.append(snapshot())
            if progress and (t - last_report >= 0.1 * (t_end - t0) or t >= t_end):
                progress(f"co-simulation t = {t:.4g} / {t_end:.4g} s")
                last_report = t

        values = {}
        for name in self.order:
            data = np.array([s[name] for s in series])
            for k, var in enumerate(record[name]):
                values[f"{name}.{var}"] = data[:, k]
        d = np.array(defects).reshape(-1, len(conns))
        return CoSimResult(time=np.array(times), values=values, step_sizes=np.array(steps),
                           coupling_defect={c.label: d[:, k] for k, c in enumerate(self.connections)},
                           sweeps=np.array(sweeps_used, dtype=int), iteration_converged=np.array(settled, bool),
                           rejected=rejected, messages=messages, extrapolation=extrapolation)

    @staticmethod
    def _restore(inst, saved) -> None:
        for n, state in saved.items():
            inst[n].restore(state)

    def _macro_step(self, inst, conns, gains, src_ref, dst_ref, t, h, y_now, y_prev, t_prev,
                    extrapolation, iterations, tolerance, saved):
        """One macro step with up to ``1 + iterations`` sweeps; None if a slave discarded it."""
        n = len(conns)
        y_new = np.full(n, np.nan)
        u_used = np.full(n, np.nan)
        if extrapolation == "linear" and y_prev is not None:
            slope = (y_now - y_prev) / (t - t_prev)
        else:
            slope = np.zeros(n)
        ok = iterations == 0
        for sweep in range(1 + iterations):
            if sweep > 0:
                self._restore(inst, saved)
            fresh = np.zeros(n, dtype=bool)
            u_sweep = np.full(n, np.nan)
            for name in self.order:
                idx = [k for k, c in enumerate(conns) if c[2] == name]
                known = {k: bool(fresh[k] or sweep > 0) for k in idx}
                for k in idx:
                    if extrapolation == "constant":
                        base = y_new[k] if known[k] else y_now[k]
                    else:   # step mean of the linear inter-/extrapolant
                        base = 0.5 * (y_now[k] + y_new[k]) if known[k] else y_now[k] + slope[k] * (0.5 * h)
                    u_sweep[k] = gains[k] * base
                inst[name].set_real([dst_ref[k] for k in idx], [u_sweep[k] for k in idx])
                if not inst[name].do_step(t, h):
                    return None
                if extrapolation == "linear" and idx:
                    # outputs with direct feedthrough must see the inputs' end-of-step values
                    end = [gains[k] * (y_new[k] if known[k] else y_now[k] + slope[k] * h) for k in idx]
                    inst[name].set_real([dst_ref[k] for k in idx], end)
                for k, c in enumerate(conns):
                    if c[0] == name:
                        y_new[k] = inst[name].get_real([src_ref[k]])[0]
                        fresh[k] = True
            change = np.max(np.abs(u_sweep - u_used), initial=0.0) if sweep > 0 else np.inf
            u_used = u_sweep
            if sweep > 0 and change <= tolerance:
                ok = True
                break
        else:
            if iterations > 0:
                # the last sweep's inputs vs what the latest outputs ask for
                final = gains * (y_new if extrapolation == "constant" else 0.5 * (y_now + y_new))
                ok = bool(np.max(np.abs(final - u_used), initial=0.0) <= tolerance)
        return y_new, u_used, sweep + 1, ok
