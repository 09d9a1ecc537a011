"""The co-simulation master: the controller and plant FMUs coupled at a fixed communication step
with fmpy (Gauss-Seidel order, the controller first).

One macro step at time t_k:

    plant outputs y(t_k) -> controller inputs -> controller doStep(t_k, h) -> controller outputs u_k
    -> plant inputs -> plant doStep(t_k, h)

The controller's doStep runs its sample at t_k on the inputs set just before it, so u_k is the
control of a digital controller that samples y(t_k) and holds u_k over [t_k, t_k + h) with no
extra delay. Connections are made by equal variable names (plant output ``x`` -> controller
input ``x``, controller output ``u1`` -> plant input ``u1``). The value-reference arrays and
buffers are allocated once; in the loop, the controller's input buffer *is* the first part of
the plant's output buffer (and the plant's input buffer the first part of the controller's
output buffer), so a connection costs no copy.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from fmpy import calloc, free

try:
    from fmpy.logging import addLoggerProxy
except Exception:  # pragma: no cover - fmpy ships the proxy for linux64
    addLoggerProxy = None

STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


class FmuError(RuntimeError):
    """An FMU call failed; carries the FMU's own messages and the simulation time."""

    def __init__(self, unit: str, function: str, t: float, messages: list[str]):
        self.unit = unit
        self.function = function
        self.time = t
        self.messages = messages
        last = messages[-1] if messages else "(the FMU logged no message)"
        super().__init__(f"{unit}: {function} failed at t = {t:.6g} s: {last}")


class Slave:
    """One FMU instance, with its log messages collected."""

    def __init__(self, path: str, instance_name: str, unzipdir: str | None = None):
        self.path = path
        self.name = instance_name
        self.md = read_model_description(path)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        self._own_unzipdir = unzipdir is None
        self.unzipdir = unzipdir or extract(path)
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        cb = fmi2CallbackFunctions()
        cb.logger = self._logger
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        if addLoggerProxy is not None:
            addLoggerProxy(ctypes.byref(cb))
        self._callbacks = cb
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self._call("fmi2Instantiate", lambda: self.fmu.instantiate(callbacks=cb, loggingOn=False), 0.0)
        self.time = 0.0

    def _log(self, env, instance, status, category, message):
        self.messages.append((status, category.decode(errors="replace"), message.decode(errors="replace")))

    def error_messages(self) -> list[str]:
        return [m for s, _, m in self.messages if s >= 2]

    def _call(self, function, thunk, t):
        try:
            return thunk()
        except FMICallException as e:
            raise FmuError(self.name, function, t, self.error_messages() or [str(e)]) from None
        except Exception as e:  # instantiate returning NULL raises a plain exception in fmpy
            raise FmuError(self.name, function, t, self.error_messages() or [str(e)]) from None

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def names(self, causality: str) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def set_values(self, values: dict):
        """Sets parameters or inputs by name; enumerations accept item names."""
        for name, value in values.items():
            if name not in self.variables:
                raise KeyError(f"{self.md.modelName} has no variable named {name!r}")
            v = self.variables[name]
            vr = [v.valueReference]
            if v.type == "Real":
                self._call("fmi2SetReal", lambda: self.fmu.setReal(vr, [float(value)]), self.time)
            elif v.type in ("Integer", "Enumeration"):
                if isinstance(value, str):
                    items = {i.name: i.value for i in v.declaredType.items}
                    if value not in items:
                        raise KeyError(f"{name}: {value!r} is not one of {sorted(items)}")
                    value = items[value]
                self._call("fmi2SetInteger", lambda: self.fmu.setInteger(vr, [int(value)]), self.time)
            elif v.type == "Boolean":
                self._call("fmi2SetBoolean", lambda: self.fmu.setBoolean(vr, [bool(value)]), self.time)
            else:
                raise TypeError(f"{name}: variables of type {v.type} are not supported")

    def get(self, name: str) -> float:
        return self.fmu.getReal([self.vr(name)])[0]

    def initialize(self, start: float, stop: float | None):
        self._call("fmi2SetupExperiment", lambda: self.fmu.setupExperiment(startTime=start, stopTime=stop), start)
        self._call("fmi2EnterInitializationMode", self.fmu.enterInitializationMode, start)
        self._call("fmi2ExitInitializationMode", self.fmu.exitInitializationMode, start)
        self.time = start

    def reset(self):
        self.messages.clear()
        self._call("fmi2Reset", self.fmu.reset, self.time)
        self.time = 0.0

    def close(self):
        try:
            self.fmu.freeInstance()
        except Exception:
            pass
        try:
            self.fmu.freeLibrary()
        except Exception:
            pass
        if self._own_unzipdir:
            shutil.rmtree(self.unzipdir, ignore_errors=True)


def _array(n):
    arr = np.zeros(n, dtype=np.float64)
    return arr, arr.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


@dataclass
class Result:
    """Time series of one co-simulation: ``time`` and one array per recorded variable."""

    time: np.ndarray
    series: dict = field(default_factory=dict)
    wall_seconds: float = 0.0
    error: FmuError | None = None

    def __getitem__(self, name):
        return self.time if name == "time" else self.series[name]


class CoSimulation:
    """The two FMUs coupled by equal variable names; reusable across runs (``fmi2Reset``)."""

    def __init__(self, controller_path: str, plant_path: str, instance_suffix: str = ""):
        self.controller = Slave(controller_path, "controller" + instance_suffix)
        self.plant = Slave(plant_path, "plant" + instance_suffix)
        c_in = self.controller.names("input")
        p_out = self.plant.names("output")
        p_in = self.plant.names("input")
        c_out = self.controller.names("output")
        # Controller inputs fed by plant outputs of the same name (the rest keep their values,
        # e.g. the external reference inputs); plant inputs fed by controller outputs.
        self.to_controller = [n for n in c_in if n in p_out]
        self.to_plant = [n for n in p_in if n in c_out]
        if not self.to_controller or not self.to_plant:
            raise ValueError("the FMUs share no variable names; nothing to connect")
        self._initialized = False

    def connections(self) -> list[tuple[str, str]]:
        return [(f"plant.{n}", f"controller.{n}") for n in self.to_controller] + [
            (f"controller.{n}", f"plant.{n}") for n in self.to_plant
        ]

    def run(
        self,
        duration: float,
        step: float = 1e-3,
        controller_params: dict | None = None,
        plant_params: dict | None = None,
        record_plant: list[str] | None = None,
        record_controller: list[str] | None = None,
        start: float = 0.0,
    ) -> Result:
        """Flies ``duration`` seconds; on an FMU error returns what was recorded up to it, with
        ``result.error`` set."""
        if not (step > 0 and duration > 0):
            raise ValueError(f"duration and step must be positive (got {duration}, {step})")
        c, p = self.controller, self.plant
        if self._initialized:
            c.reset()
            p.reset()
        self._initialized = True
        n_steps = int(round(duration / step))
        stop = start + n_steps * step
        c.set_values(controller_params or {})
        p.set_values(plant_params or {})
        c.initialize(start, stop)
        p.initialize(start, stop)

        rec_p = list(self.to_controller) + [n for n in (record_plant or []) if n not in self.to_controller]
        rec_c = list(self.to_plant) + [n for n in (record_controller or []) if n not in self.to_plant]
        n_p, n_c = len(rec_p), len(rec_c)
        vr_p_out = (ctypes.c_uint * n_p)(*[p.vr(n) for n in rec_p])
        vr_c_in = (ctypes.c_uint * len(self.to_controller))(*[c.vr(n) for n in self.to_controller])
        vr_c_out = (ctypes.c_uint * n_c)(*[c.vr(n) for n in rec_c])
        vr_p_in = (ctypes.c_uint * len(self.to_plant))(*[p.vr(n) for n in self.to_plant])
        buf_p, ptr_p = _array(n_p)
        buf_c, ptr_c = _array(n_c)
        n_conn_c, n_conn_p = len(self.to_controller), len(self.to_plant)
        rows_p = np.full((n_steps + 1, n_p), np.nan)
        rows_c = np.full((n_steps + 1, n_c), np.nan)

        cf, pf = c.fmu, p.fmu
        cc, pc = cf.component, pf.component
        c_get, c_set, c_step = cf.fmi2GetReal, cf.fmi2SetReal, cf.fmi2DoStep
        p_get, p_set, p_step = pf.fmi2GetReal, pf.fmi2SetReal, pf.fmi2DoStep
        error = None
        k = 0
        t = start
        wall0 = time.perf_counter()
        try:
            for k in range(n_steps):
                t = start + k * step
                unit, fn = "plant", "fmi2GetReal"
                p_get(pc, vr_p_out, n_p, ptr_p)
                rows_p[k] = buf_p
                unit, fn = "controller", "fmi2SetReal"
                c_set(cc, vr_c_in, n_conn_c, ptr_p)
                fn = "fmi2DoStep"
                c_step(cc, t, step, 1)
                fn = "fmi2GetReal"
                c_get(cc, vr_c_out, n_c, ptr_c)
                rows_c[k] = buf_c
                unit, fn = "plant", "fmi2SetReal"
                p_set(pc, vr_p_in, n_conn_p, ptr_c)
                fn = "fmi2DoStep"
                p_step(pc, t, step, 1)
            k = n_steps
            t = stop
            p_get(pc, vr_p_out, n_p, ptr_p)
            rows_p[k] = buf_p
            c_get(cc, vr_c_out, n_c, ptr_c)
            rows_c[k] = buf_c
        except FMICallException:
            slave = c if unit == "controller" else p
            error = FmuError(slave.name, fn, t, slave.error_messages())
        wall = time.perf_counter() - wall0
        last = k + 1 if error is None else k
        times = start + np.arange(last) * step
        series = {}
        for i, n in enumerate(rec_p):
            series[n] = rows_p[:last, i]
        for i, n in enumerate(rec_c):
            series[n if n not in series else "controller." + n] = rows_c[:last, i]
        if error is None:
            for s in (c, p):
                try:
                    s.fmu.terminate()
                except FMICallException:
                    pass
        return Result(time=times, series=series, wall_seconds=wall, error=error)

    def close(self):
        self.controller.close()
        self.plant.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def fly(controller_path, plant_path, duration, step=1e-3, **kwargs) -> Result:
    """One co-simulation run with fresh instances."""
    with CoSimulation(controller_path, plant_path) as sim:
        return sim.run(duration, step, **kwargs)
