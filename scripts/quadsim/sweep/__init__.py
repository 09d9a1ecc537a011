"""Monte Carlo robustness campaigns on Dask: ``scripts/fly sweep``.

The subpackage's modules:

* :mod:`quadsim.sweep.run` -- the sweep itself: its definition, the seeds and draws, runs.csv,
  the dispatch to the workers, the ``sweep`` subcommand (the module docstring documents it);
* :mod:`quadsim.sweep.worker` -- the worker side: flies one (run, algorithm) pair;
* :mod:`quadsim.sweep.ship` -- the worker plugin that carries the code and the FMUs to the workers;
* :mod:`quadsim.sweep.report` -- summary.json, report.md and the figures, from runs.csv alone;
* :mod:`quadsim.sweep.bench` -- sweep throughput with 1 and 2 workers
  (``python -m quadsim.sweep.bench``).

What the rest of the package (and the tests) use is re-exported here (not ``run.ship``: the name
is the submodule ``quadsim.sweep.ship``).
"""

from __future__ import annotations

from .run import (
    STATUSES,
    Sweep,
    SweepError,
    Vary,
    build_sweep,
    connect,
    cores,
    definition,
    format_row,
    local_cluster,
    main,
    package_files,
    pairs,
    prepare,
    register,
    run_seed,
    run_sweep,
    task,
    unit_draw,
)

__all__ = [
    "STATUSES",
    "Sweep",
    "SweepError",
    "Vary",
    "build_sweep",
    "connect",
    "cores",
    "definition",
    "format_row",
    "local_cluster",
    "main",
    "package_files",
    "pairs",
    "prepare",
    "register",
    "run_seed",
    "run_sweep",
    "task",
    "unit_draw",
]
