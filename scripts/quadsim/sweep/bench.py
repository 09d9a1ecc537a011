"""Sweep throughput with 1 and 2 Dask workers: ``python -m quadsim.sweep.bench`` (with
``scripts/`` on ``PYTHONPATH``, e.g. ``PYTHONPATH=scripts .venv/bin/python -m quadsim.sweep.bench``).

Starts two LocalClusters (1 and 2 worker processes, one thread each), ships the code and FMUs to
both and warms every worker up (its FMUs loaded, its instances made), then flies the same sweep
-- ``--runs`` runs of ``--scenario`` for one ``--algorithm``, ``--duration`` s each, run i with
its own derived seed -- on each cluster, interleaved (1, 2, 1, 2, ...) ``--reps`` times, through
the sweep's own dispatch (``quadsim.sweep.run.sweep_results_dask``: one task per flight, results in
completion order). A batch is timed from its first submission to its last result; nothing is
written to disk. One run is one flight here (a single algorithm).

Beside each Dask batch the same flights (the same task dicts, the same
``quadsim.sweep.worker.fly_task``) go through a plain ``concurrent.futures.ProcessPoolExecutor``
of as many processes (spawned, each with the FMUs installed and its instances made before the
timing), interleaved Dask 1, pool 1, Dask 2, pool 2, ...; ``dask_vs_pool`` is the median over
the reps of Dask's flights/s over the pool's (target >= 0.95), and the rows of both paths must be
identical (``same_rows``).

Prints ONE JSON line on stdout (progress on stderr):

    {"benchmark": "quadsim.sweep", "runs_per_second": {"1": R1, "2": R2}, "ratio": R2 / R1,
     "runs_per_second_reps": {"1": [...], "2": [...]}, "ratio_reps": [...], "runs": N,
     "duration_s": S, "step_s": H, "scenario": "...", "algorithm": "...", "reps": K,
     "pool_runs_per_second": {"1": P1, "2": P2}, "dask_vs_pool": {"1": D1/P1, "2": D2/P2},
     "dask_vs_pool_reps": {...}, "same_rows": true,
     "cores": C, "statistic": "median over reps; ratio = median of the per-rep ratios"}

Options: ``--runs`` (default 40), ``--duration`` (5), ``--reps`` (3), ``--scenario`` (case2),
``--algorithm`` (eso_rbf), ``--seed`` (1). Exit status 1 if a flight failed.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import multiprocessing
import statistics
import sys
import time

from .. import modeldesc
from .. import scenarios as S
from ..build import CONTROLLER_FMU, PLANT_FMU
from . import run as W


def _log(msg) -> None:
    print(f"sweep_bench: {msg}", file=sys.stderr, flush=True)


def _rows_key(rows) -> list:
    """The rows without their timing, in runs.csv order (to compare two paths)."""
    return sorted((r["run"], r["algorithm"], r["status"], r["rmse"], r["max_error"]) for r in rows)


def batch(sw, client, rows: list | None = None) -> float:
    """Flies all of ``sw``'s pairs on ``client``; returns flights per second."""
    todo = W.pairs(sw)
    t0 = time.perf_counter()
    bad = 0
    for row in W.sweep_results_dask(sw, todo, client, ship_first=False):
        W.format_row(sw, row)
        bad += row["status"] != "ok"
        if rows is not None:
            rows.append(row)
    dt = time.perf_counter() - t0
    if bad:
        raise RuntimeError(f"{bad} flight(s) failed; see a sweep of the same arguments for the messages")
    return len(todo) / dt


def _pool_init(paths_by_hash: dict) -> None:
    from . import worker

    worker.install(paths_by_hash)


def pool_fly(task: dict) -> dict:
    from . import worker

    return worker.fly_task(task)


def pool(processes: int, sw) -> concurrent.futures.ProcessPoolExecutor:
    """A spawned process pool whose processes know ``sw``'s FMUs (as the Dask plugin does)."""
    paths = {sw.fmu_hashes[0]: sw.controller_fmu, sw.fmu_hashes[1]: sw.plant_fmu}
    ctx = multiprocessing.get_context("spawn")
    return concurrent.futures.ProcessPoolExecutor(processes, mp_context=ctx, initializer=_pool_init, initargs=(paths,))


def pool_batch(sw, ex: concurrent.futures.ProcessPoolExecutor, rows: list | None = None) -> float:
    """The same flights as :func:`batch` through a plain process pool; flights per second."""
    tasks = [W.task(sw, run, alg) for run, alg in W.pairs(sw)]
    t0 = time.perf_counter()
    out = list(ex.map(pool_fly, tasks, chunksize=1))
    dt = time.perf_counter() - t0
    bad = sum(r["status"] != "ok" for r in out)
    if bad:
        raise RuntimeError(f"{bad} flight(s) failed in the process pool")
    if rows is not None:
        rows.extend(out)
    return len(tasks) / dt


def measure(
    runs=40,
    duration=5.0,
    reps=3,
    scenario="case2",
    algorithm="eso_rbf",
    seed=1,
    controller_fmu=CONTROLLER_FMU,
    plant_fmu=PLANT_FMU,
    log=_log,
) -> dict:
    from distributed import Client

    sc = S.load(scenario)
    mk = lambda n, s: W.Sweep(sc, [algorithm], n, float(duration), sc.step, s, [], controller_fmu, plant_fmu)  # noqa: E731
    clusters, clients, pools = {}, {}, {}
    same = True
    try:
        for k in (1, 2):
            clusters[k] = W.local_cluster(k)
            clients[k] = Client(clusters[k], set_as_default=False)
            warm = mk(2 * k, seed + 10_000)
            W.ship(clients[k], warm)
            batch(warm, clients[k])  # every worker loads its FMUs once, outside the timing
            pools[k] = pool(k, warm)
            pool_batch(warm, pools[k])  # likewise every pool process
            log(f"{k} worker(s) ready")
        rps: dict[int, list[float]] = {1: [], 2: []}
        prs: dict[int, list[float]] = {1: [], 2: []}
        for r in range(reps):
            for k in (1, 2):
                d_rows: list = []
                p_rows: list = []
                rps[k].append(batch(mk(runs, seed + r), clients[k], d_rows))
                prs[k].append(pool_batch(mk(runs, seed + r), pools[k], p_rows))
                same = same and _rows_key(d_rows) == _rows_key(p_rows)
            log(
                f"rep {r + 1}/{reps}: Dask {rps[1][-1]:.2f} and {rps[2][-1]:.2f} runs/s, "
                f"pool {prs[1][-1]:.2f} and {prs[2][-1]:.2f}"
            )
    finally:
        for c in list(clients.values()) + list(clusters.values()):
            try:
                c.close()
            except Exception:
                pass
        for ex in pools.values():
            ex.shutdown()
    ratios = [b / a for a, b in zip(rps[1], rps[2])]
    vs = {k: [d / p for d, p in zip(rps[k], prs[k])] for k in (1, 2)}
    return {
        "benchmark": "quadsim.sweep",
        "runs_per_second": {"1": statistics.median(rps[1]), "2": statistics.median(rps[2])},
        "ratio": statistics.median(ratios),
        "runs_per_second_reps": {"1": rps[1], "2": rps[2]},
        "ratio_reps": ratios,
        "pool_runs_per_second": {"1": statistics.median(prs[1]), "2": statistics.median(prs[2])},
        "dask_vs_pool": {"1": statistics.median(vs[1]), "2": statistics.median(vs[2])},
        "dask_vs_pool_reps": {"1": vs[1], "2": vs[2]},
        "same_rows": same,
        "runs": runs,
        "duration_s": float(duration),
        "step_s": sc.step,
        "scenario": sc.name,
        "algorithm": algorithm,
        "reps": reps,
        "cores": W.cores(),
        "statistic": "median over reps; ratio = median of the per-rep ratios",
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadsim.sweep.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=40)
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--scenario", default="case2")
    p.add_argument("--algorithm", default="eso_rbf", choices=modeldesc.algorithm_names(CONTROLLER_FMU))
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    if a.runs < 1 or a.reps < 1 or not a.duration > 0:
        p.error("--runs and --reps must be at least 1, --duration positive")
    try:
        out = measure(a.runs, a.duration, a.reps, a.scenario, a.algorithm, a.seed)
    except RuntimeError as e:
        print(f"sweep_bench: {e}", file=sys.stderr)
        return 1
    print(json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
