"""What a sweep sends to every Dask worker: the ``quadsim`` package's code and the two FMUs, as
bytes (no shared file system needed), in one worker plugin.

This module imports nothing of ``quadsim`` and is pickled BY VALUE (``cloudpickle
.register_pickle_by_value``), so a worker that has never seen ``quadsim`` can unpickle the
plugin. Its ``setup`` (run by Dask on every worker, and on every worker that joins later)
writes, once per content hash, the package into ``<worker local dir>/quadsim-sweep/code-<hash>/``,
each FMU into ``<worker local dir>/quadsim-sweep/fmu/<hash>.fmu`` and the master's native
stepping loop (when the client has it) into ``.../native/<hash>.so`` (the worker's own
temporary directory, which Dask removes when the worker closes), puts the code first on
``sys.path`` (dropping a ``quadsim`` imported from elsewhere, so that every worker runs the
client's code) and tells ``quadsim.sweep.worker`` where the FMUs are. ``teardown`` frees the
cached FMU instances.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Callable

from distributed.diagnostics.plugin import WorkerPlugin

PLUGIN_NAME = "quadsim-sweep"


def _write_once(path: str, data: bytes) -> None:
    if os.path.isfile(path) and os.path.getsize(path) == len(data):
        return
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = f"{path}.{os.getpid()}.part"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def install_code(root: str, code_hash: str, files: dict) -> str:
    """Writes the package under ``root/code-<hash>/`` and makes it the ``quadsim`` imported."""
    code_dir = os.path.join(root, f"code-{code_hash[:16]}")
    for rel, data in files.items():
        _write_once(os.path.join(code_dir, rel), data)
    loaded = sys.modules.get("quadsim")
    here = os.path.join(code_dir, "quadsim")
    if loaded is not None and os.path.dirname(os.path.abspath(getattr(loaded, "__file__", "") or "")) != here:
        try:  # free the instances of the code we replace
            sys.modules["quadsim.sweep.worker"].close_all()
        except Exception:
            pass
        for name in [n for n in sys.modules if n == "quadsim" or n.startswith("quadsim.")]:
            del sys.modules[name]
    if code_dir in sys.path:
        sys.path.remove(code_dir)
    sys.path.insert(0, code_dir)
    import importlib

    importlib.invalidate_caches()
    return code_dir


def quiet_profiler(worker) -> None:
    """Stops the worker's statistical profiler (``distributed.worker.profile``): every 10 ms it
    takes the GIL from the flight to walk the task thread's stack, on top of the flight's own
    time (measured: the worker process used 15 % more CPU per flight than a process-pool
    process, 11 % with the profiler stopped). Stopped here, in the plugin, it is stopped on an
    external cluster's workers too; the local cluster also starts them without it."""
    pcs = getattr(worker, "periodic_callbacks", None)
    if not pcs:
        return
    for name in ("profile", "profile-cycle"):
        pc = pcs.pop(name, None)
        if pc is not None:
            pc.stop()


class SweepShipment(WorkerPlugin):
    """The code and the FMUs of a sweep, for the workers of a Dask cluster."""

    idempotent = False

    def __init__(self, code_hash: str, code_files: dict, fmus: dict, native_loop: bytes | None = None) -> None:
        self.code_hash = code_hash
        self.code_files = code_files  # relative path -> bytes
        self.fmus = fmus  # sha256 -> bytes
        self.native_loop = native_loop  # the master's native stepping loop (a shared library), or None

    def setup(self, worker=None) -> None:
        base = getattr(worker, "local_directory", None) or tempfile.mkdtemp(prefix="quadsim-sweep-")
        root = os.path.join(base, "quadsim-sweep")
        install_code(root, self.code_hash, self.code_files)
        paths = {}
        for h, data in self.fmus.items():
            path = os.path.join(root, "fmu", f"{h}.fmu")
            _write_once(path, data)
            paths[h] = path
        from quadsim import master
        from quadsim.sweep import worker as sweep_worker

        sweep_worker.install(paths)
        # the worker's master uses the client's native loop, or none (then its Python loop: the
        # same results); never a library that happens to sit where the shipped code points
        master.NATIVE_LOOP_PATH = None
        if self.native_loop is not None:
            import hashlib

            path = os.path.join(root, "native", f"{hashlib.sha256(self.native_loop).hexdigest()[:16]}.so")
            _write_once(path, self.native_loop)
            master.NATIVE_LOOP_PATH = path
        quiet_profiler(worker)

    def teardown(self, worker=None) -> None:
        mod = sys.modules.get("quadsim.sweep.worker")
        if mod is not None:
            mod.close_all()


def _task_function() -> Callable[[dict], dict]:
    def fly(task: dict) -> dict:
        from quadsim.sweep import worker as sweep_worker

        return sweep_worker.fly_task(task)

    return fly


def _chunk_function() -> Callable[[list], list]:
    def fly_many(tasks: list) -> list:
        from quadsim.sweep import worker as sweep_worker

        return [sweep_worker.fly_task(t) for t in tasks]

    return fly_many


fly = _task_function()
"""The task function of a sweep. A local function, so that Dask cannot pickle it by reference
(plain pickle refuses local objects) and pickles it by value with cloudpickle: the scheduler,
which unpickles every task, can then do so without ``quadsim``; on the worker it runs the code
the plugin installed."""

fly_many = _chunk_function()
"""The task function of a sweep: several flights in one task (``quadsim.sweep.run.chunk_sizes``),
pickled by value like :data:`fly`."""
