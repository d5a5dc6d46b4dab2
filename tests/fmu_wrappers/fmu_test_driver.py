"""A minimal FMU driver on fmpy's low-level API for the tests (independent of fmu_wrappers.master)."""
from __future__ import annotations

import shutil

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException


class Driver:
    """Instantiate one FMU (FMI 2 or 3), collect its log, get/set reals and strings, step, save state."""

    def __init__(self, path, name="x"):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.version = int(self.md.fmiVersion[0])
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = []
        kw = dict(guid=self.md.guid, unzipDirectory=self.dir,
                  modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        if self.version == 2:
            import fmpy
            from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                                   fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
            self.fmu = FMU2Slave(**kw)
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.log.append((status, msg.decode())))
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
            self._cb = cb
            self.fmu.instantiate(callbacks=cb, loggingOn=True)
        else:
            from fmpy.fmi3 import FMU3Slave
            self.fmu = FMU3Slave(**kw)
            self.fmu.instantiate(loggingOn=True,
                                 logMessage=lambda env, status, cat, msg: self.log.append((status, msg.decode())))

    def set(self, **values):
        for name, value in values.items():
            ref = [self.vr[name]]
            if isinstance(value, str):
                self.fmu.setString(ref, [value])
            elif isinstance(value, bool):
                self.fmu.setBoolean(ref, [value])
            elif isinstance(value, int):
                (self.fmu.setInteger if self.version == 2 else self.fmu.setInt32)(ref, [value])
            elif self.version == 2:
                self.fmu.setReal(ref, [float(value)])
            else:
                self.fmu.setFloat64(ref, [float(value)])

    def get(self, *names):
        refs = [self.vr[n] for n in names]
        values = self.fmu.getReal(refs) if self.version == 2 else self.fmu.getFloat64(refs)
        return values if len(values) > 1 else values[0]

    def init(self, start=0.0):
        if self.version == 2:
            self.fmu.setupExperiment(startTime=start)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=start)
        self.fmu.exitInitializationMode()

    def step(self, t, h):
        """True if taken, False if discarded."""
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            return True
        except FMICallException as exc:
            if exc.status == 2:
                return False
            raise

    def get_state(self):
        return self.fmu.getFMUstate() if self.version == 2 else self.fmu.getFMUState()

    def set_state(self, s):
        (self.fmu.setFMUstate if self.version == 2 else self.fmu.setFMUState)(s)

    def serialize(self, s):
        return self.fmu.serializeFMUstate(s) if self.version == 2 else self.fmu.serializeFMUState(s)

    def deserialize(self, b):
        return self.fmu.deSerializeFMUstate(b) if self.version == 2 else self.fmu.deserializeFMUState(b)

    def errors(self):
        return [m for status, m in self.log if status >= 2]

    def close(self):
        try:
            self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)
