"""Helpers shared by the FMU tests: instances through fmpy's low-level API with a capturing logger."""

import shutil
from ctypes import byref

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    defaultCallbacks,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi1 import printLogMessage
from fmpy.logging import addLoggerProxy

JOINTS = (1, 2, 3)

# fmpy's native logger proxy (which formats the variadic message) forwards to ONE process-wide
# Python logger: the one of the last addLoggerProxy call, shared with fmpy's defaultCallbacks. An
# Instance below installs its own; once that callback is freed, any FMU instantiated with fmpy's
# default callbacks (simulate_fmu, scripts/fmu_cosim.py) that logs would call freed memory. So
# every callback ever installed is kept alive, and close() hands the proxy back to fmpy's printer.
_INSTALLED = []
_PRINTER = fmi2CallbackLoggerTYPE(printLogMessage)


def _restore_default_logger():
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _PRINTER
    addLoggerProxy(byref(callbacks))


def names(prefix):
    return [f"{prefix}[{j}]" for j in JOINTS]


def max_abs_diff(a, b, columns):
    return max(float(np.max(np.abs(a[c] - b[c]))) for c in columns)


class Instance:
    """An FMU instance (CS or ME) whose log messages are captured in `self.messages`."""

    def __init__(self, filename, kind="CoSimulation", name="test"):
        self.md = read_model_description(filename)
        self.dir = extract(filename)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        cls = FMU2Slave if kind == "CoSimulation" else FMU2Model
        interface = self.md.coSimulation if kind == "CoSimulation" else self.md.modelExchange
        self.fmu = cls(guid=self.md.guid, unzipDirectory=self.dir,
                       modelIdentifier=interface.modelIdentifier, instanceName=name)
        self.messages = []

        def log(component, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._log = fmi2CallbackLoggerTYPE(log)
        _INSTALLED.append(self._log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._log
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory
        addLoggerProxy(byref(self.callbacks))

    def instantiate(self):
        self.fmu.instantiate(callbacks=self.callbacks)
        return self

    def init(self, start=None, stop=None):
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop)
        if start:
            self.set(start)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def refs(self, variable_names):
        return [self.vr[n] for n in variable_names]

    def get(self, variable_names):
        return self.fmu.getReal(self.refs(variable_names))

    def set(self, values):
        """Set values by name, each with its type's setter (fmi2SetInteger for Integer variables,
        fmi2SetReal otherwise)."""
        integers = {n: v for n, v in values.items() if self.types[n] == "Integer"}
        reals = {n: v for n, v in values.items() if n not in integers}
        if integers:
            self.fmu.setInteger(self.refs(list(integers)), [int(v) for v in integers.values()])
        if reals:
            self.fmu.setReal(self.refs(list(reals)), list(reals.values()))

    def get_int(self, variable_names):
        return self.fmu.getInteger(self.refs(variable_names))

    def last_message(self):
        assert self.messages, "nothing was logged"
        return self.messages[-1]

    def close(self):
        try:
            self.fmu.freeInstance()
        finally:
            _restore_default_logger()
            shutil.rmtree(self.dir, ignore_errors=True)


def load_master():
    """scripts/fmu_cosim.py as a module (the co-simulation master and its scoring helper)."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "fmu_cosim.py"
    spec = importlib.util.spec_from_file_location("fmu_cosim", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
