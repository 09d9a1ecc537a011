"""The flights of a campaign (``scripts/fly tune``, ``scripts/fly compare``): what one flight
is, the cache that makes a campaign resumable, where the flights run, and the command-line
pieces both commands share (``--workers``/``--scheduler``, the reproducing command, the
``--resume`` check).

A flight is (scenario, algorithm, run index, controller overrides): the plant seed of run i is
the sweep's (:func:`quadsim.sweep.run_seed` of the scenario's seed and i), so flights are paired
by run across algorithms and gain sets exactly as in a sweep. It is flown by the sweep's worker
(:func:`quadsim.sweep.worker.fly_task` with ``full``: errors over the whole run and after the
onset, the effort metrics, lost).

**The cache** (``DIR/flights.jsonl``): one JSON line per flown flight, keyed by the SHA-256 of
the flight's task (every parameter of both FMUs, duration, step, onset, coupling and the FMUs'
content hashes), written and flushed as each flight lands. A campaign asks for its flights; the
ones in the cache are not flown again. So an interrupted campaign run again with ``--resume``
flies only what is missing, and -- the flights being deterministic -- ends with the same files.
At the end the file is rewritten with the campaign's flights only, in the campaign's order, with
no timing in it (timings are printed, never written), so it is the same file however the
campaign was split.
"""

from __future__ import annotations

import hashlib
import json
import os
import shlex
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from .. import metrics as M
from .. import modeldesc
from .. import scenarios as S
from ..common import UsageError, count_arg

ROW_KEYS = (
    "status",
    "message",
    "rmse",
    "max_error",
    "rmse_after_onset",
    "mean_abs_error",
    "mean_abs_error_after_onset",
    "effort",
    "lost",
    "excursion",
)
"""What the cache keeps of a worker's row (not its wall time, nor its batch position)."""


class CampaignError(Exception):
    """A campaign that cannot start or go on (one line); exit status 1."""


@dataclass(frozen=True)
class Flight:
    """One flight of a campaign: ``label`` names its gain set (``default``, ``tuned``,
    ``trial 17``) for the reports; ``gains`` are the controller overrides it flies with."""

    scenario: str
    algorithm: str
    run: int
    label: str
    gains: tuple


def task_of(sc: S.Scenario, f: Flight, fmu_hashes: tuple, controller_md) -> dict:
    """The worker task of flight ``f`` in scenario ``sc`` (``sc.name == f.scenario``); the
    effort metrics' limits from the flight's controller parameters (``controller_md``: the
    controller FMU's model description, for the start values)."""
    from ..runner import controller_limits
    from ..sweep import run_seed

    seed = run_seed(sc.seed, f.run)
    cp, pp = sc.parameters(f.algorithm, seed, {"controller": dict(f.gains)})
    limits = controller_limits(controller_md, cp)
    return {
        "run": f.run,
        "algorithm": f.algorithm,
        "seed": seed,
        "duration": sc.duration,
        "step": sc.step,
        "onset": sc.onset,
        "controller_params": cp,
        "plant_params": pp,
        "fmus": list(fmu_hashes),
        "varied": [],
        "coupling": "gauss-seidel",
        "full": True,
        "limits": limits,
    }


def task_key(task: dict) -> str:
    """The cache key of a task: SHA-256 of its canonical JSON (``run`` left out: the seed and
    the parameters are in it)."""
    body = {k: v for k, v in task.items() if k != "run"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


class FlightCache:
    """``DIR/flights.jsonl``: key -> the flight's row (see the module docstring)."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.rows: dict[str, dict] = {}
        self.meta: dict[str, dict] = {}
        if os.path.exists(path):
            with open(path, "rb") as fb:
                data = fb.read()
            if data and not data.endswith(b"\n"):  # a line cut short by a kill
                data = data[: data.rfind(b"\n") + 1]
                with open(path, "r+b") as fw:
                    fw.truncate(len(data))
            for n, line in enumerate(data.decode().splitlines(), 1):
                try:
                    d = json.loads(line)
                    self.rows[d["key"]] = d["row"]
                    self.meta[d["key"]] = d["flight"]
                except (json.JSONDecodeError, KeyError, TypeError):
                    raise CampaignError(f"{path}, line {n}: not a flight record of this campaign") from None
        self._f = open(path, "a")

    def get(self, key: str) -> dict | None:
        return self.rows.get(key)

    def add(self, key: str, flight: dict, row: dict) -> None:
        row = M.json_ready({k: row.get(k) for k in ROW_KEYS})
        self.rows[key] = row
        self.meta[key] = flight
        self._f.write(json.dumps({"key": key, "flight": flight, "row": row}, sort_keys=True) + "\n")
        self._f.flush()

    def close(self) -> None:
        self._f.close()

    def rewrite(self, keys: Iterable[str]) -> None:
        """The file with exactly ``keys`` (flown, in this order, each once)."""
        self._f.close()
        tmp = self.path + ".tmp"
        seen = set()
        with open(tmp, "w") as f:
            for k in keys:
                if k in seen or k not in self.rows:
                    continue
                seen.add(k)
                f.write(json.dumps({"key": k, "flight": self.meta[k], "row": self.rows[k]}, sort_keys=True) + "\n")
        os.replace(tmp, self.path)
        self._f = open(self.path, "a")


def flight_record(f: Flight, task: dict) -> dict:
    return {
        "scenario": f.scenario,
        "algorithm": f.algorithm,
        "run": f.run,
        "seed": task["seed"],
        "gains": f.label,
        "overrides": dict(f.gains),
    }


class Fleet:
    """Where a campaign's flights run: in this process (``workers = 0``), on a LocalCluster of
    ``workers`` processes (default one per core), or on the Dask cluster at ``scheduler``. The
    cluster starts at the first flight that is not in the cache; the code and the FMUs are sent
    to it once (``quadsim.sweep.ship``)."""

    def __init__(
        self, controller_fmu: str, plant_fmu: str, workers: int | None = None, scheduler: str | None = None
    ) -> None:
        from ..sweep.run import sha256_file

        self.fmus = (controller_fmu, plant_fmu)
        self.hashes = (sha256_file(controller_fmu), sha256_file(plant_fmu))
        self.workers = workers
        self.scheduler = scheduler
        self.client: Any = None
        self.cluster: Any = None
        self.flown = 0
        self.flying_seconds = 0.0
        self.scenarios: dict[str, S.Scenario] = {}

    def _start(self) -> None:
        from ..sweep import run as sweep_run

        if self.client is not None or self.workers == 0:
            return
        if self.scheduler:
            self.client = sweep_run.connect(self.scheduler)
        else:
            from distributed import Client

            self.cluster = sweep_run.local_cluster(self.workers or sweep_run.cores())
            self.client = Client(self.cluster, set_as_default=False)
        sweep_run.ship_fmus(self.client, self.fmus, self.hashes)

    def close(self) -> None:
        for thing in (self.client, self.cluster):
            if thing is not None:
                try:
                    thing.close()
                except BaseException:
                    pass
        self.client = self.cluster = None

    def where(self) -> str:
        if self.workers == 0:
            return "in this process"
        if self.scheduler:
            return f"on the Dask cluster at {self.scheduler}"
        return f"on a local Dask cluster of {self.workers or 'one worker per core'}" + (
            " workers" if self.workers else ""
        )

    def flown_text(self) -> str:
        """'flew N flight(s) WHERE (R flights/s)': what this fleet flew, for the final line."""
        rate = f" ({self.flown / self.flying_seconds:.2f} flights/s)" if self.flying_seconds > 0 else ""
        return f"flew {self.flown} flight(s) {self.where()}{rate}"

    def task(self, f: Flight) -> dict:
        return task_of(self.scenarios[f.scenario], f, self.hashes, modeldesc.model_description(self.fmus[0]))

    def fly(
        self, flights: list[Flight], cache: FlightCache, progress: Callable[[int], None] | None = None
    ) -> tuple[list, list]:
        """(rows, cache keys) of ``flights`` (in their order), flying those not in ``cache``; a flight
        whose worker failed (worker_error) raises CampaignError after the others landed."""
        from ..sweep import run as sweep_run

        tasks = [self.task(f) for f in flights]
        keys = [task_key(t) for t in tasks]
        todo = sorted({k: i for i, k in reversed(list(enumerate(keys))) if cache.get(k) is None}.values())
        if progress is not None and len(flights) > len(todo):
            progress(len(flights) - len(todo))
        if todo:
            self._start()
            batch = []
            for n, i in enumerate(todo):
                t = dict(tasks[i])
                t["run"] = n  # the position in this batch: the worker's rows come back by it
                batch.append(t)
            t0 = time.perf_counter()
            if self.client is None:
                results = sweep_run.results_serial(
                    list(range(len(batch))), batch.__getitem__, dict(zip(self.hashes, self.fmus))
                )
            else:
                results = sweep_run.results_dask(list(range(len(batch))), batch.__getitem__, self.client)
            lost_workers = []
            try:
                for row in results:
                    i = todo[row["run"]]
                    if row["status"] == "worker_error":
                        lost_workers.append(f"{flights[i].scenario}/{flights[i].algorithm}: {row['message']}")
                    else:
                        cache.add(keys[i], flight_record(flights[i], tasks[i]), row)
                    if progress is not None:
                        progress(1)
            finally:
                results.close()
            self.flying_seconds += time.perf_counter() - t0
            self.flown += len(todo) - len(lost_workers)
            if lost_workers:
                raise CampaignError(
                    f"{len(lost_workers)} flight(s) failed in the workers, not in the FMUs (first: {lost_workers[0]}); "
                    "run the same command with --resume"
                )
        return [cache.rows[k] for k in keys], keys


def run_interruptible(body: Callable[[], int], out: str) -> int:
    """Runs ``body`` with SIGINT/SIGTERM turned into :class:`quadsim.sweep.run.Interrupted`
    (:func:`quadsim.sweep.run.interrupts`): the flights landed so far are in
    ``out``/flights.jsonl and the message says how to go on."""
    from ..sweep.run import Interrupted, interrupts

    try:
        with interrupts():
            return body()
    except Interrupted as e:
        print(
            f"quadsim: interrupted; the flights flown so far are in {out}/flights.jsonl: the same command with "
            "--resume goes on from them",
            file=sys.stderr,
        )
        return 128 + e.signum
    except CampaignError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return 1


# --- what tune and compare share on the command line ---------------------------------------------


def add_fleet_options(p) -> None:
    def workers(text: str) -> int:
        import argparse

        if text.strip() == "0":
            return 0
        try:
            return count_arg("--workers")(text)
        except argparse.ArgumentTypeError as e:
            raise argparse.ArgumentTypeError(f"{e} (or 0: in this process)") from None

    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=workers,
        metavar="K",
        help="LocalCluster worker processes (default: one per core; 0: fly in this process, no Dask)",
    )
    where.add_argument("--scheduler", metavar="ADDRESS", help="use an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def reproducing_command(argv: list) -> str:
    """The command that reproduces the outputs: argv without what does not change them."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
            continue
        if a in ("--resume", "--quiet"):
            continue
        if a in ("--workers", "--scheduler", "--out"):
            skip = True
            continue
        if a.startswith(("--workers=", "--scheduler=", "--out=")):
            continue
        out.append(a)
    return "scripts/fly " + " ".join(shlex.quote(a) for a in out)


def check_definition(out: str, name: str, doc: dict, resume: bool) -> None:
    """Refuses a DIR that holds another campaign's flights (UsageError, one line)."""

    path = os.path.join(out, name)
    has_flights = os.path.exists(os.path.join(out, "flights.jsonl"))
    if has_flights and not resume:
        raise UsageError(
            f"{out} holds a campaign (flights.jsonl): add --resume to go on with it, or choose another --out"
        )
    if resume and os.path.exists(path):
        try:
            with open(path) as f:
                old = json.load(f)
        except (OSError, json.JSONDecodeError):
            raise UsageError(f"--resume: cannot read {path}") from None
        for k in doc:
            if old.get(k) != doc[k]:
                raise UsageError(
                    f"--resume: {out} holds another campaign: different {k} ({json.dumps(old.get(k))[:60]} in {name}, "
                    f"{json.dumps(doc[k])[:60]} now); use the same arguments or another --out"
                )
