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
output buffer), so a connection costs no copy. Those buffers are the rows of the recording
itself (row k of preallocated arrays, addressed by two integer ranges), so recording costs no
copy either; the FMI functions are called through ctypes prototypes of our own that take plain
addresses, and the six statuses of a step are checked once (no fmpy wrapper per call). The loop
itself runs in native code when ``build/lib/libquadsim_cosim_loop.so`` is there
(:data:`NATIVE_LOOP_PATH`, crate ``cosim_loop``): the same six calls in the same order, through
the function pointers of the libraries fmpy loaded, so the same results bit for bit at twice the
speed; otherwise in :func:`run_steps`.

The FMI 3.0 archives (``build/fmu/fmi3/``, ``scripts/fly run --fmi 3``) are flown the same way:
:class:`Slave` drives an ``fmpy.fmi3.FMU3Slave`` for a description with ``fmiVersion="3.0"``,
and the six calls are ``fmi3GetFloat64``, ``fmi3SetFloat64`` and ``fmi3DoStep`` (FMI 3.0 §2.2.7.2,
§4.2.1), in :func:`run_steps` (the native loop calls FMI 2.0 signatures only). Both versions run
the same model code on the same values, so the two pairs fly the same flights bit for bit.

The result has n + 1 rows, t_0 .. t_n. Row k < n holds y(t_k) and the outputs of the
controller's sample k (u_k, and the reference x_d(t_k) it used); the last row holds y(t_n)
beside the outputs of sample n - 1, still held (there is no sample at the stop time).
"""

from __future__ import annotations

import ctypes
import itertools
import os
import shutil
import time
import weakref
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import partial
from typing import Any, cast

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave

try:
    from fmpy.logging import addLoggerProxy
except Exception:  # pragma: no cover - fmpy ships the proxy for linux64
    addLoggerProxy = None

STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]
COUPLINGS = ("gauss-seidel", "jacobi", "fmpy-jacobi")
REAL_TYPES = ("Real", "Float64")
"""fmpy's type name of a 64-bit floating-point variable in FMI 2.0 and in FMI 3.0."""
FMI3_FUNCTIONS = {
    "fmi2Instantiate": "fmi3InstantiateCoSimulation",
    "fmi2SetReal": "fmi3SetFloat64",
    "fmi2SetInteger": "fmi3SetInt32",
    "fmi2SetBoolean": "fmi3SetBoolean",
    "fmi2GetReal": "fmi3GetFloat64",
    "fmi2DoStep": "fmi3DoStep",
    "fmi2SetupExperiment": "fmi3EnterInitializationMode",
    "fmi2EnterInitializationMode": "fmi3EnterInitializationMode",
    "fmi2ExitInitializationMode": "fmi3ExitInitializationMode",
    "fmi2Reset": "fmi3Reset",
}
"""The FMI 3.0 function that does what an FMI 2.0 one does here (for call names in errors)."""
IN_USE = "_in_use"
"""The suffix of the controller's calculated parameters: the value in use of a parameter that
may be derived from the vehicle (``max_tilt_in_use``, ...)."""


class FmuError(RuntimeError):
    """An FMU call failed; carries the FMU's own messages and the simulation time."""

    def __init__(self, unit: str, function: str, t: float, messages: list[str]) -> None:
        self.unit = unit
        self.function = function
        self.time = t
        self.messages = messages
        last = messages[-1] if messages else "(the FMU logged no message)"
        super().__init__(f"{unit}: {function} failed at t = {t:.6g} s: {last}")


_SLAVES: weakref.WeakValueDictionary[int, Slave] = weakref.WeakValueDictionary()
_NEXT_ID = itertools.count(1)


def _register(slave) -> int:
    env_id = next(_NEXT_ID)
    _SLAVES[env_id] = slave
    return env_id


ORPHAN_MESSAGES: list[tuple[str, int, str, str]] = []
"""(instance, status, category, message) of FMUs instantiated by others (e.g. fmpy's own
``simulate_ssp``, whose callbacks carry no componentEnvironment) while our dispatcher holds
fmpy's proxy; bounded to the last 1000."""


def _dispatch(env, instance, status, category, message) -> None:
    slave = _SLAVES.get(env) if env else None
    if slave is not None:
        slave._log(status, category or b"", message or b"")
    else:
        ORPHAN_MESSAGES.append(
            (
                (instance or b"").decode(errors="replace"),
                status,
                (category or b"").decode(errors="replace"),
                (message or b"").decode(errors="replace"),
            )
        )
        del ORPHAN_MESSAGES[:-1000]


_DISPATCH_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def claim_logger_proxy() -> None:
    """Points fmpy's native logger proxy (one global target per process) at our dispatcher
    again, in case other code registered its own logger since (fmpy's simulate_fmu does)."""
    if addLoggerProxy is not None:
        cb = fmi2CallbackFunctions()
        cb.logger = _DISPATCH_LOGGER
        cb.allocateMemory = _ALLOCATE
        cb.freeMemory = _FREE
        addLoggerProxy(ctypes.byref(cb))


class Slave:
    """One FMU instance, with its log messages collected."""

    def __init__(self, path: str, instance_name: str, unzipdir: str | None = None) -> None:
        self.path = path
        self.name = instance_name
        self.md = read_model_description(path)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        self._own_unzipdir = unzipdir is None
        self.unzipdir = unzipdir or extract(path)
        self.fmi3 = str(self.md.fmiVersion).startswith("3")
        if self.fmi3:
            # FMI 3.0's logger takes no format arguments: fmpy calls a Python function directly.
            self.fmu: Any = FMU3Slave(
                guid=self.md.guid,
                unzipDirectory=self.unzipdir,
                modelIdentifier=self.md.coSimulation.modelIdentifier,
                instanceName=instance_name,
            )
            self._call("fmi2Instantiate", lambda: self.fmu.instantiate(loggingOn=False, logMessage=self._log3), 0.0)
            self.time = 0.0
            return
        # fmpy's native logger proxy keeps ONE global target (the logger of the last callbacks
        # struct it was given), so every FMU in the process logs through whichever Python
        # logger was registered last. One process-wide dispatcher, never freed, routes each
        # message to its Slave by the componentEnvironment we hand the FMU (instance name as
        # a fallback).
        self._env_id = _register(self)
        cb = fmi2CallbackFunctions()
        cb.logger = _DISPATCH_LOGGER
        cb.allocateMemory = _ALLOCATE
        cb.freeMemory = _FREE
        cb.componentEnvironment = self._env_id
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

    def _log(self, status, category, message) -> None:
        self.messages.append((status, category.decode(errors="replace"), message.decode(errors="replace")))

    def _log3(self, env, status, category, message) -> None:
        self._log(status, category or b"", message or b"")

    def function(self, fmi2_name: str) -> str:
        """The name of the FMI function of this FMU's version that does what ``fmi2_name`` does."""
        return FMI3_FUNCTIONS.get(fmi2_name, fmi2_name) if self.fmi3 else fmi2_name

    def error_messages(self) -> list[str]:
        return [m for s, _, m in self.messages if s >= 2]

    def _call(self, function: str, thunk: Callable[[], Any], t: float) -> Any:
        function = self.function(function)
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

    def check_settable(self, values: dict, what: str) -> None:
        """ValueError (one line) for a name this FMU does not have, or an enumeration item name
        it does not know -- before anything is set."""
        for name, value in values.items():
            v = self.variables.get(name)
            if v is None:
                settable = [x.name for x in self.md.modelVariables if x.causality in ("parameter", "input")]
                raise ValueError(
                    f"{what}: the {self.name} FMU ({self.md.modelName}) has no variable {name!r}; "
                    f"its parameters and inputs are: {', '.join(settable)}"
                )
            if v.type == "Enumeration" and isinstance(value, str):
                items = [i.name for i in v.declaredType.items]
                if value not in items:
                    raise ValueError(f"{what}: {name} = {value!r} is not one of {', '.join(items)}")

    def check_recordable(self, names: list[str], what: str) -> None:
        """ValueError (one line) for a name that cannot be recorded: unknown, or not a Real (the
        recording reads fmi2GetReal, and FMI 2.0 value references are per type, so an Integer's
        reference would read some other Real)."""
        for name in names:
            v = self.variables.get(name)
            if v is None or v.type not in REAL_TYPES:
                outputs = [x.name for x in self.md.modelVariables if x.causality == "output" and x.type in REAL_TYPES]
                why = "has no variable" if v is None else f"can record Real variables only, not the {v.type}"
                raise ValueError(
                    f"{what}: the {self.name} FMU ({self.md.modelName}) {why} {name!r}; its Real outputs are: "
                    f"{', '.join(outputs)} (any other Real variable can be recorded too)"
                )

    def set_values(self, values: dict) -> None:
        """Sets parameters or inputs by name; enumerations accept item names. ValueError for an
        unknown name or item (nothing is set then)."""
        self.check_settable(values, "set_values")
        for name, value in values.items():
            v = self.variables[name]
            vr = [v.valueReference]
            if self.fmi3:
                self._set3(v, vr, value)
            elif v.type == "Real":
                self._call("fmi2SetReal", partial(self.fmu.setReal, vr, [float(value)]), self.time)
            elif v.type in ("Integer", "Enumeration"):
                if isinstance(value, str):
                    value = {i.name: i.value for i in v.declaredType.items}[value]
                self._call("fmi2SetInteger", partial(self.fmu.setInteger, vr, [int(value)]), self.time)
            elif v.type == "Boolean":
                self._call("fmi2SetBoolean", partial(self.fmu.setBoolean, vr, [bool(value)]), self.time)
            else:
                raise TypeError(f"{name}: variables of type {v.type} are not supported")

    def _set3(self, v, vr: list[int], value) -> None:
        """One FMI 3.0 set: Float64, Int32, Enumeration (with fmi3SetInt64, FMI 3.0 §2.2.7.2),
        Boolean."""
        if v.type == "Float64":
            self._call("fmi3SetFloat64", partial(self.fmu.setFloat64, vr, [float(value)]), self.time)
        elif v.type in ("Int32", "Enumeration"):
            if isinstance(value, str):
                value = {i.name: i.value for i in v.declaredType.items}[value]
            if v.type == "Int32":
                self._call("fmi3SetInt32", partial(self.fmu.setInt32, vr, [int(value)]), self.time)
            else:
                self._call("fmi3SetInt64", partial(self.fmu.setInt64, vr, [int(value)]), self.time)
        elif v.type == "Boolean":
            self._call("fmi3SetBoolean", partial(self.fmu.setBoolean, vr, [bool(value)]), self.time)
        else:
            raise TypeError(f"{v.name}: variables of type {v.type} are not supported")

    def get(self, name: str) -> float:
        if self.fmi3:
            return float(self.fmu.getFloat64([self.vr(name)])[0])
        return self.fmu.getReal([self.vr(name)])[0]

    def initialize(self, start: float, stop: float | None) -> None:
        if self.fmi3:
            enter = partial(self.fmu.enterInitializationMode, startTime=start, stopTime=stop)
            self._call("fmi3EnterInitializationMode", enter, start)
            self._call("fmi3ExitInitializationMode", self.fmu.exitInitializationMode, start)
            self.time = start
            return
        self._call("fmi2SetupExperiment", lambda: self.fmu.setupExperiment(startTime=start, stopTime=stop), start)
        self._call("fmi2EnterInitializationMode", self.fmu.enterInitializationMode, start)
        self._call("fmi2ExitInitializationMode", self.fmu.exitInitializationMode, start)
        self.time = start

    def reset(self) -> None:
        self.messages.clear()
        self._call("fmi2Reset", self.fmu.reset, self.time)
        self.time = 0.0

    def close(self) -> None:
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


def _raw(fmu: Any, name: str) -> Callable[..., int]:
    """A fresh ctypes function object for one FMI function of ``fmu``'s library, with no
    ``argtypes``: the loop passes ready-made ctypes objects (pointers, sizes, doubles), so no
    argument is converted per call (``argtypes`` conversion was 27 % of the loop's Python cost,
    measured by the benchmark, ``quadsim.bench``). fmpy's own function objects are left
    untouched; the loop checks the status itself.

    The function is looked up through a ``ctypes.PyDLL`` on the same library handle, so the
    call keeps the GIL: a ``CDLL`` function releases and re-takes it around every call, six
    times per macro step, and in a process with a second Python thread (a Dask worker's event
    loop) each re-take can wait for that thread. The calls are microseconds long; other
    threads still get the GIL between bytecodes at the interpreter's switch interval. The FMU
    runs the same code either way (its results are bit-identical)."""
    lib = ctypes.PyDLL(fmu.dll._name, handle=fmu.dll._handle)
    f = lib[name]
    f.restype = ctypes.c_int
    return cast("Callable[..., int]", f)


STEP_CALLS = (
    ("plant", "fmi2GetReal"),
    ("controller", "fmi2SetReal"),
    ("controller", "fmi2DoStep"),
    ("controller", "fmi2GetReal"),
    ("plant", "fmi2SetReal"),
    ("plant", "fmi2DoStep"),
)
"""The six FMI calls of one Gauss-Seidel macro step, in order: (unit, function)."""
STEP_CALLS3 = tuple((unit, FMI3_FUNCTIONS[f]) for unit, f in STEP_CALLS)
"""The same with FMI 3.0's functions."""

Statuses = tuple[int, int, int, int, int, int]


@dataclass(frozen=True)
class StepCalls:
    """What the six calls of a macro step take besides their per-step arguments: the six
    functions, the two instances, the value references and their counts, the communication step
    and ``noSetFMUStatePriorToCurrentPoint``. Each field is passed to the function as it is, so
    the caller decides what ctypes converts per call: :meth:`raw` (the master's) makes every
    argument a ctypes object once, for functions without ``argtypes``."""

    p_get: Callable[..., int]
    c_set: Callable[..., int]
    c_step: Callable[..., int]
    c_get: Callable[..., int]
    p_set: Callable[..., int]
    p_step: Callable[..., int]
    plant: Any
    controller: Any
    vr_p_out: Any
    n_p_out: Any
    vr_c_in: Any
    n_c_in: Any
    vr_c_out: Any
    n_c_out: Any
    vr_p_in: Any
    n_p_in: Any
    h: Any
    no_set_prior: Any

    @classmethod
    def raw(
        cls,
        controller: FMU2Slave,
        plant: FMU2Slave,
        vr_p_out: list[int],
        vr_c_in: list[int],
        vr_c_out: list[int],
        vr_p_in: list[int],
        step: float,
    ) -> StepCalls:
        """The master's calls: fresh ctypes function objects without ``argtypes`` (:func:`_raw`)
        and every argument a ctypes object made here, so nothing is converted per call.
        ``vr_p_out`` (read from the plant) and ``vr_c_out`` (read from the controller) may be
        longer than the connections ``vr_c_in`` and ``vr_p_in``: their first entries are the
        connected variables, the rest are recorded only."""

        def uints(vrs: list[int]) -> ctypes.Array[ctypes.c_uint]:
            return (ctypes.c_uint * len(vrs))(*vrs)

        if isinstance(controller, FMU3Slave):
            return cls._raw3(controller, plant, uints, vr_p_out, vr_c_in, vr_c_out, vr_p_in, step)
        return cls(
            p_get=_raw(plant, "fmi2GetReal"),
            c_set=_raw(controller, "fmi2SetReal"),
            c_step=_raw(controller, "fmi2DoStep"),
            c_get=_raw(controller, "fmi2GetReal"),
            p_set=_raw(plant, "fmi2SetReal"),
            p_step=_raw(plant, "fmi2DoStep"),
            plant=ctypes.c_void_p(plant.component),
            controller=ctypes.c_void_p(controller.component),
            vr_p_out=uints(vr_p_out),
            n_p_out=ctypes.c_size_t(len(vr_p_out)),
            vr_c_in=uints(vr_c_in),
            n_c_in=ctypes.c_size_t(len(vr_c_in)),
            vr_c_out=uints(vr_c_out),
            n_c_out=ctypes.c_size_t(len(vr_c_out)),
            vr_p_in=uints(vr_p_in),
            n_p_in=ctypes.c_size_t(len(vr_p_in)),
            h=ctypes.c_double(step),
            no_set_prior=ctypes.c_int(1),
        )

    @classmethod
    def _raw3(cls, controller, plant, uints, vr_p_out, vr_c_in, vr_c_out, vr_p_in, step: float) -> StepCalls:
        """:meth:`raw` for FMI 3.0 FMUs: the same four-argument get/set and doStep calls, each a
        closure that adds what FMI 3.0 adds -- ``nValues`` (= the number of value references: every
        variable is a scalar) and ``fmi3DoStep``'s four out-arguments (FMU-owned flags, never set:
        the FMUs have no event mode and never return early)."""
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        outs = (*(ctypes.byref(f) for f in flags), ctypes.byref(last))

        def getset(fmu: Any, name: str) -> Callable[..., int]:
            f = _raw(fmu, name)
            return lambda inst, vr, n, values: f(inst, vr, n, values, n)

        def do_step(fmu: Any) -> Callable[..., int]:
            f = _raw(fmu, "fmi3DoStep")
            return lambda inst, t, h, no_set_prior: f(inst, t, h, no_set_prior, *outs)

        return cls(
            p_get=getset(plant, "fmi3GetFloat64"),
            c_set=getset(controller, "fmi3SetFloat64"),
            c_step=do_step(controller),
            c_get=getset(controller, "fmi3GetFloat64"),
            p_set=getset(plant, "fmi3SetFloat64"),
            p_step=do_step(plant),
            plant=ctypes.c_void_p(plant.component),
            controller=ctypes.c_void_p(controller.component),
            vr_p_out=uints(vr_p_out),
            n_p_out=ctypes.c_size_t(len(vr_p_out)),
            vr_c_in=uints(vr_c_in),
            n_c_in=ctypes.c_size_t(len(vr_c_in)),
            vr_c_out=uints(vr_c_out),
            n_c_out=ctypes.c_size_t(len(vr_c_out)),
            vr_p_in=uints(vr_p_in),
            n_p_in=ctypes.c_size_t(len(vr_p_in)),
            h=ctypes.c_double(step),
            no_set_prior=ctypes.c_bool(True),
        )


def run_steps(
    calls: StepCalls,
    times: Iterable[Any],
    p_out: Iterable[Any],
    c_in: Iterable[Any],
    c_out: Iterable[Any],
    p_in: Iterable[Any],
) -> tuple[Any, Statuses] | None:
    """THE co-simulation stepping loop (the master's, and the benchmark's): for each step k,
    the six calls of :data:`STEP_CALLS` on the k-th element of each iterable --

        plant fmi2GetReal(vr_p_out) -> p_out[k]; controller fmi2SetReal(vr_c_in) <- c_in[k];
        controller fmi2DoStep(times[k], h); controller fmi2GetReal(vr_c_out) -> c_out[k];
        plant fmi2SetReal(vr_p_in) <- p_in[k]; plant fmi2DoStep(times[k], h)

    -- with the six statuses checked once per step. Gauss-Seidel passes the same buffers as
    ``p_out`` and ``c_in`` (and as ``c_out`` and ``p_in``); Jacobi passes the previous step's.
    Stops at the shortest iterable. Returns None, or (times[k], the six statuses) of the first
    step where a call returned fmi2Discard, fmi2Error or fmi2Fatal (nothing after it is called).
    """
    p_get, c_set, c_step = calls.p_get, calls.c_set, calls.c_step
    c_get, p_set, p_step = calls.c_get, calls.p_set, calls.p_step
    pc, cc, h, flag = calls.plant, calls.controller, calls.h, calls.no_set_prior
    vr_p_out, n_p_out, vr_c_in, n_c_in = calls.vr_p_out, calls.n_p_out, calls.vr_c_in, calls.n_c_in
    vr_c_out, n_c_out, vr_p_in, n_p_in = calls.vr_c_out, calls.n_c_out, calls.vr_p_in, calls.n_p_in
    for t, po, ci, co, pi in zip(times, p_out, c_in, c_out, p_in):
        s1 = p_get(pc, vr_p_out, n_p_out, po)
        s2 = c_set(cc, vr_c_in, n_c_in, ci)
        s3 = c_step(cc, t, h, flag)
        s4 = c_get(cc, vr_c_out, n_c_out, co)
        s5 = p_set(pc, vr_p_in, n_p_in, pi)
        s6 = p_step(pc, t, h, flag)
        if (s1 | s2 | s3 | s4 | s5 | s6) > 1:  # fmi2Discard, fmi2Error, fmi2Fatal
            return t, (s1, s2, s3, s4, s5, s6)
    return None


NATIVE_LOOP_PATH: str | None = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
    "build",
    "lib",
    "libquadsim_cosim_loop.so",
)
"""The native stepping loop (crate ``cosim_loop``, built by scripts/build-fmus): the same six
calls per step as :func:`run_steps`, in machine code (bit-identical results; about 3 µs of
interpreter per step saved). A Dask worker is told where its copy is (``quadsim.sweep.ship``).
Without the file, or with the environment variable ``QUADSIM_NATIVE_LOOP=0``, the master runs
:func:`run_steps`."""

_native_lib: dict[str, Any] = {}


class _NativeCalls(ctypes.Structure):
    """``StepCalls`` of cosim_loop/src/lib.rs (``#[repr(C)]``)."""

    _fields_ = [
        *((name, ctypes.c_void_p) for name in ("p_get", "c_set", "c_step", "c_get", "p_set", "p_step")),
        ("plant", ctypes.c_void_p),
        ("controller", ctypes.c_void_p),
        ("vr_p_out", ctypes.c_void_p),
        ("n_p_out", ctypes.c_size_t),
        ("vr_c_in", ctypes.c_void_p),
        ("n_c_in", ctypes.c_size_t),
        ("vr_c_out", ctypes.c_void_p),
        ("n_c_out", ctypes.c_size_t),
        ("vr_p_in", ctypes.c_void_p),
        ("n_p_in", ctypes.c_size_t),
        ("h", ctypes.c_double),
        ("no_set_prior", ctypes.c_int),
    ]


def native_loop() -> Any:
    """The native ``quadsim_run_steps`` function, or None (see :data:`NATIVE_LOOP_PATH`)."""
    path = NATIVE_LOOP_PATH
    if os.environ.get("QUADSIM_NATIVE_LOOP", "1") == "0" or not path or not os.path.isfile(path):
        return None
    f = _native_lib.get(path)
    if f is None:
        f = ctypes.CDLL(path).quadsim_run_steps
        f.restype = ctypes.c_size_t
        f.argtypes = [ctypes.POINTER(_NativeCalls), ctypes.c_size_t, *[ctypes.c_void_p] * 5, ctypes.c_void_p]
        _native_lib[path] = f
    return f


def run_steps_native(
    f: Any,
    calls: StepCalls,
    times: np.ndarray,
    p_out: np.ndarray,
    c_in: np.ndarray,
    c_out: np.ndarray,
    p_in: np.ndarray,
) -> tuple[Any, Statuses] | None:
    """:func:`run_steps` through the native loop ``f``: ``times`` (float64) and the four row
    address arrays (uint64, one address per step) as numpy arrays; the same return value."""

    def addr(x: Any) -> int | None:
        return ctypes.cast(x, ctypes.c_void_p).value

    nc = _NativeCalls(
        addr(calls.p_get), addr(calls.c_set), addr(calls.c_step), addr(calls.c_get), addr(calls.p_set),
        addr(calls.p_step), calls.plant.value, calls.controller.value, addr(calls.vr_p_out), calls.n_p_out.value,
        addr(calls.vr_c_in), calls.n_c_in.value, addr(calls.vr_c_out), calls.n_c_out.value, addr(calls.vr_p_in),
        calls.n_p_in.value, calls.h.value, calls.no_set_prior.value,
    )  # fmt: skip
    arrays = [np.ascontiguousarray(times, dtype=np.float64)] + [
        np.ascontiguousarray(a, dtype=np.uint64) for a in (p_out, c_in, c_out, p_in)
    ]
    n = len(arrays[0])
    if any(len(a) != n for a in arrays):
        raise ValueError("run_steps_native: the time and row arrays differ in length")
    statuses = (ctypes.c_int * 6)()
    k = f(ctypes.byref(nc), n, *(a.ctypes.data for a in arrays), ctypes.addressof(statuses))
    if k >= n:
        return None
    st = cast(Statuses, tuple(int(v) for v in statuses))
    if max(st) <= 1:
        raise RuntimeError(f"the native loop stopped at step {k} of {n} without a failed call")
    return ctypes.c_double(float(arrays[0][k])), st


@dataclass
class Result:
    """Time series of one co-simulation: ``time`` and one array per recorded variable."""

    time: np.ndarray
    series: dict = field(default_factory=dict)
    wall_seconds: float = 0.0
    error: FmuError | None = None
    in_use: dict = field(default_factory=dict)
    """The controller's calculated parameters (``*_in_use``: the limits and gains it derived from
    the vehicle), read once after initialisation, by name without the suffix."""

    def __getitem__(self, name: str) -> np.ndarray:
        return self.time if name == "time" else self.series[name]


class CoSimulation:
    """The two FMUs coupled by equal variable names; reusable across runs (``fmi2Reset``)."""

    def __init__(self, controller_path: str, plant_path: str, instance_suffix: str = "") -> None:
        self.controller = Slave(controller_path, "controller" + instance_suffix)
        self.plant = Slave(plant_path, "plant" + instance_suffix)
        c_in = self.controller.names("input")
        p_out = self.plant.names("output")
        p_in = self.plant.names("input")
        c_out = self.controller.names("output")
        # Controller inputs fed by plant outputs of the same name (the rest keep their values,
        # e.g. the external reference inputs); plant inputs fed by controller outputs.
        # The controller's values in use (calculated parameters), read after each initialisation.
        self.in_use_names = [
            v.name
            for v in self.controller.md.modelVariables
            if v.causality == "calculatedParameter" and v.name.endswith(IN_USE) and v.type in REAL_TYPES
        ]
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
        coupling: str = "gauss-seidel",
    ) -> Result:
        """Flies ``duration`` seconds; on an FMU error returns what was recorded up to it, with
        ``result.error`` set.

        ``coupling``: ``"gauss-seidel"`` (default: the plant gets u_k of the sample at t_k),
        ``"jacobi"`` (both FMUs step on the values of the previous communication point: the
        plant integrates [t_k, t_k + h) with u_{k-1}, the first step with the controller's
        outputs before its first sample), or ``"fmpy-jacobi"`` (Jacobi with every connection
        starting at 0, as ``fmpy.ssp.simulate_ssp`` does: the controller's first sample sees
        y = 0 and the plant's first step gets u = 0). The row layout is the same for all three.
        """
        if not (step > 0 and duration > 0):
            raise ValueError(f"duration and step must be positive (got {duration}, {step})")
        if coupling not in COUPLINGS:
            raise ValueError(f"coupling must be one of {', '.join(COUPLINGS)}, not {coupling!r}")
        c, p = self.controller, self.plant
        # every name checked before anything is reset, set or initialised
        p.check_recordable(list(record_plant or []), "record_plant")
        c.check_recordable(list(record_controller or []), "record_controller")
        c.check_settable(controller_params or {}, "controller_params")
        p.check_settable(plant_params or {}, "plant_params")
        claim_logger_proxy()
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
        in_use = {name[: -len(IN_USE)]: c.get(name) for name in self.in_use_names}

        rec_p = list(self.to_controller) + [n for n in (record_plant or []) if n not in self.to_controller]
        rec_c = list(self.to_plant) + [n for n in (record_controller or []) if n not in self.to_plant]
        n_p, n_c = len(rec_p), len(rec_c)
        n_conn_c = len(self.to_controller)
        calls = StepCalls.raw(
            c.fmu,
            p.fmu,
            vr_p_out=[p.vr(n) for n in rec_p],
            vr_c_in=[c.vr(n) for n in self.to_controller],
            vr_c_out=[c.vr(n) for n in rec_c],
            vr_p_in=[p.vr(n) for n in self.to_plant],
            step=step,
        )
        # The recording *is* the buffer: each step the plant's outputs are read straight into
        # row k of rows_p, whose first n_conn_c entries are then the controller's inputs, and
        # the controller's outputs into row k of rows_c, whose first n_conn_p entries are the
        # plant's inputs. No copy, no per-step allocation: every argument of every call in the
        # loop (row pointers, times) is a ctypes object made before the loop starts.
        rows_p = np.zeros((n_steps + 1, n_p), dtype=np.float64)
        rows_c = np.zeros((n_steps + 1, n_c), dtype=np.float64)
        stride_p, stride_c = 8 * n_p, 8 * n_c
        base_p, base_c = rows_p.ctypes.data, rows_c.ctypes.data
        ptr = ctypes.c_void_p
        # Row k's address, per step; the times t_k = start + k h (the same doubles either way).
        steps = np.arange(n_steps, dtype=np.uint64)
        addr_p = np.uint64(base_p) + np.uint64(stride_p) * steps
        addr_c = np.uint64(base_c) + np.uint64(stride_c) * steps
        times = start + np.arange(n_steps) * step
        # Gauss-Seidel: each plant row feeds the controller and each controller row the plant, in
        # place. Jacobi: the plant steps on the controller outputs of the previous row; before the
        # first step those are the controller's outputs after initialisation ("jacobi") or zeros
        # ("fmpy-jacobi", which also feeds the controller's first sample zeros).
        c_in_addr, p_in_addr = addr_p, addr_c
        if coupling != "gauss-seidel":
            zeros_p = np.zeros(max(n_conn_c, 1))
            before_c = np.zeros(n_c)
            if coupling == "jacobi":
                calls.c_get(calls.controller, calls.vr_c_out, calls.n_c_out, ptr(before_c.ctypes.data))
            c_in_addr = addr_p.copy()
            if coupling == "fmpy-jacobi" and n_steps:
                c_in_addr[0] = zeros_p.ctypes.data
            p_in_addr = np.concatenate([np.array([before_c.ctypes.data], dtype=np.uint64), addr_c[:-1]])[:n_steps]

        error = None
        k = n_steps
        t = stop
        native = None if c.fmi3 else native_loop()
        if native is not None:
            wall0 = time.perf_counter()
            failed = run_steps_native(native, calls, times, addr_p, c_in_addr, addr_c, p_in_addr)
        else:
            # every argument of every call in the loop is a ctypes object made before it starts
            args = [[ctypes.c_double(float(x)) for x in times]] + [
                [ptr(int(x)) for x in a] for a in (addr_p, c_in_addr, addr_c, p_in_addr)
            ]
            wall0 = time.perf_counter()
            failed = run_steps(calls, *args)
        if failed is not None:
            tc, statuses = failed
            t = tc.value
            k = int(round((t - start) / step))
            for status, (unit, fn) in zip(statuses, STEP_CALLS3 if c.fmi3 else STEP_CALLS):
                if status > 1:
                    slave = c if unit == "controller" else p
                    msgs = slave.error_messages() or [
                        f"{fn} returned {STATUS[status] if status < len(STATUS) else status}"
                    ]
                    error = FmuError(slave.name, fn, t, msgs)
                    break
        if error is None:
            t = stop
            s1 = calls.p_get(calls.plant, calls.vr_p_out, calls.n_p_out, ptr(base_p + stride_p * n_steps))
            s2 = calls.c_get(calls.controller, calls.vr_c_out, calls.n_c_out, ptr(base_c + stride_c * n_steps))
            if s1 > 1 or s2 > 1:
                slave = p if s1 > 1 else c
                fn = slave.function("fmi2GetReal")
                error = FmuError(slave.name, fn, t, slave.error_messages() or [f"{fn} failed"])
                k = n_steps
        wall = time.perf_counter() - wall0
        last = n_steps + 1 if error is None else k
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
        return Result(time=times, series=series, wall_seconds=wall, error=error, in_use=in_use)

    def close(self) -> None:
        self.controller.close()
        self.plant.close()

    def __enter__(self) -> CoSimulation:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def fly(
    controller_path: str,
    plant_path: str,
    duration: float,
    step: float = 1e-3,
    *,
    controller_params: dict | None = None,
    plant_params: dict | None = None,
    record_plant: list[str] | None = None,
    record_controller: list[str] | None = None,
    start: float = 0.0,
    coupling: str = "gauss-seidel",
) -> Result:
    """Flies the controller and plant FMUs coupled by equal names for ``duration`` seconds, with
    fresh instances (freed again before returning), and returns the time series.

    Arguments:

    * ``controller_path``, ``plant_path``: the ``.fmu`` files (``build/fmu/QuadrotorController.fmu``,
      ``build/fmu/QuadrotorPlant.fmu``).
    * ``duration`` (s) and ``step`` (s, the communication step, default 1 ms): ``round(duration /
      step)`` macro steps are flown.
    * ``controller_params``, ``plant_params``: ``{name: value}`` set before initialisation.
      Enumerations take the item name (``"eso_rbf"``, ``"paper_white_noise"``) or its integer,
      Booleans ``True``/``False``. Each FMU checks its declared ranges itself: a value out of
      range is an FMU error (see ``error`` below).
    * ``record_plant``, ``record_controller``: names of further Real variables to record
      (outputs such as ``x_true``, ``d_x``, ``wind_x``; ``x_d``, ``d_hat_x``, ``g_hat_x``). The
      connected variables are always recorded: the plant's ``x y z phi theta psi phi_dot
      theta_dot psi_dot`` and the controller's ``u1 u2 u3 u4``.
    * ``start`` (s): the start time. ``coupling``: ``"gauss-seidel"`` (default),
      ``"jacobi"`` or ``"fmpy-jacobi"`` (see :meth:`CoSimulation.run`).

    The result (:class:`Result`):

    * ``result.time``: numpy array of the n + 1 communication points t_0 .. t_n (s).
    * ``result["x_true"]`` (or ``result.series["x_true"]``): one numpy array per recorded variable,
      aligned with ``result.time``. Row k < n holds the plant's outputs at t_k and the outputs of
      the controller's sample at t_k (the control u_k applied over [t_k, t_k + h), the reference
      ``x_d`` it used); the last row holds the plant at t_n beside the controller's last sample,
      held. A name both FMUs have is the plant's; the controller's is ``"controller." + name``.
    * ``result.wall_seconds``: the wall time of the stepping loop (s).
    * ``result.error``: ``None``, or the :class:`FmuError` of a failed FMU call (``unit``,
      ``function``, ``time`` and the FMU's own ``messages``); the series then stop before the
      failed step. An error while setting parameters or initialising is raised as
      :class:`FmuError` instead.

    Raises ``ValueError`` (one line, before any FMU call) for a name either FMU does not have, an
    enumeration item it does not know, a recorded variable that is not a Real, a non-positive
    ``duration`` or ``step`` or an unknown ``coupling``.

    Example (the tracking error of a Case 2 flight)::

        r = fly(c, p, 60.0, controller_params={"trajectory": "case2"},
                plant_params={"payload_model": "paper_case2", "disturbance_onset": 25},
                record_plant=["x_true"], record_controller=["x_d"])
        assert r.error is None
        e = r["x_true"][:-1] - r["x_d"][:-1]      # m, at each controller sample
    """
    with CoSimulation(controller_path, plant_path) as sim:
        return sim.run(
            duration,
            step,
            controller_params=controller_params,
            plant_params=plant_params,
            record_plant=record_plant,
            record_controller=record_controller,
            start=start,
            coupling=coupling,
        )
