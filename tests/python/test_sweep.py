"""Monte Carlo sweeps on Dask: ``scripts/fly sweep`` / ``quadsim.sweep``.

"The same runs.csv" means the same after sorting (the sweep writes it sorted) with the
wall_seconds column dropped: it is a measurement, different on every flight. Every other file
of DIR (summary.json, report.md, sweep.json, the PNG figures) must be byte for byte the same.

The sweeps fly a copy of Case 1 with its disturbance onset moved to 0.5 s, so that the seed
matters within the 2 s flights. One Dask cluster, started as the `dask scheduler` and `dask
worker` commands in a folder of their own with no PYTHONPATH (so its workers cannot import
quadsim nor see our files but through what the sweep sends them), is shared by the module.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import pathlib
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from quadsim import cli, sweep
from quadsim import metrics as M
from quadsim import scenarios as S
from quadsim.master import CoSimulation

ROOT = pathlib.Path(__file__).resolve().parents[2]
FLY = str(ROOT / "scripts" / "fly")
VENV_BIN = pathlib.Path(sys.executable).parent

ALGS = "eso_rbf,ladrc"
BASE_SEED = 7
VARY = ["--vary", "plant.m=1.0:1.4", "--vary", "controller.omega_o=15:25"]


# --- helpers -----------------------------------------------------------------------------------


def table(path) -> list:
    """runs.csv without its wall_seconds column."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    i = rows[0].index("wall_seconds")
    return [r[:i] + r[i + 1 :] for r in rows]


def records(path) -> list:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def other_files(d) -> dict:
    """Every file of DIR but runs.csv, by name, as bytes."""
    d = pathlib.Path(d)
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file() and p.name != "runs.csv"}


def assert_same_sweep(a, b) -> None:
    assert table(pathlib.Path(a) / "runs.csv") == table(pathlib.Path(b) / "runs.csv")
    fa, fb = other_files(a), other_files(b)
    assert sorted(fa) == sorted(fb)
    for name in fa:
        assert fa[name] == fb[name], f"{name} differs between {a} and {b}"


def fly_cli(*args, timeout=180, **kw):
    return subprocess.run([FLY, "sweep", *map(str, args)], capture_output=True, text=True, timeout=timeout, **kw)


def in_process(argv, out, controller_fmu, plant_fmu, client=None):
    """The same sweep as `scripts/fly sweep ARGV`, through quadsim.sweep.run_sweep in this
    process: one by one without Dask when ``client`` is None."""
    args = cli.build_parser().parse_args(["sweep", *map(str, argv)])
    sw = sweep.build_sweep(args, controller_fmu, plant_fmu)
    return sweep.run_sweep(sw, str(out), client=client, progress=False, log=lambda m: None)


def data_rows(path) -> int:
    try:
        with open(path, "rb") as f:
            return max(0, f.read().count(b"\n") - 1)
    except OSError:
        return 0


# --- fixtures ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory):
    with open(ROOT / "scripts" / "quadsim" / "scenarios" / "case1.json") as f:
        d = json.load(f)
    d["name"] = "sweeptest"
    d["onset"] = 0.5
    path = tmp_path_factory.mktemp("scenario") / "sweeptest.json"
    path.write_text(json.dumps(d))
    return str(path)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """An existing Dask cluster (scheduler + 2 single-threaded worker processes) for
    --scheduler, whose processes run outside the repository with no PYTHONPATH."""
    from distributed import Client

    home = tmp_path_factory.mktemp("dask-cluster")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MPLBACKEND")}
    sched_file = home / "scheduler.json"
    procs = []
    try:
        procs.append(
            subprocess.Popen(
                [
                    str(VENV_BIN / "dask"),
                    "scheduler",
                    "--host",
                    "127.0.0.1",
                    "--port",
                    "0",
                    "--no-dashboard",
                    "--scheduler-file",
                    str(sched_file),
                ],
                cwd=home,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
        )
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert sched_file.exists(), "the Dask scheduler did not start"
        procs.append(
            subprocess.Popen(
                [
                    str(VENV_BIN / "dask"),
                    "worker",
                    "--scheduler-file",
                    str(sched_file),
                    "--nworkers",
                    "2",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--local-directory",
                    str(home),
                ],
                cwd=home,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
        )
        client = Client(scheduler_file=str(sched_file), timeout="30s", set_as_default=False)
        client.wait_for_workers(2, timeout=60)
        assert client.scheduler is not None
        address = client.scheduler.address
        yield {"address": address, "client": client}
        client.close()
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory, scenario_file, cluster, controller_fmu, plant_fmu):
    """The same small sweep (4 runs x 2 algorithms x 2 s) four ways."""
    base = tmp_path_factory.mktemp("sweeps")
    argv = [scenario_file, "--runs", 4, "--algorithms", ALGS, *VARY, "--duration", 2, "--seed", BASE_SEED]
    out = {k: base / k for k in ("workers2", "workers1", "scheduler", "serial")}
    runs = {}
    for k in ("workers2", "workers1"):
        runs[k] = fly_cli(*argv, "--workers", k[-1], "--out", out[k])
    runs["scheduler"] = fly_cli(*argv, "--scheduler", cluster["address"], "--out", out["scheduler"])
    in_process(argv, out["serial"], controller_fmu, plant_fmu)
    for k, r in runs.items():
        assert r.returncode == 0, f"{k}: {r.stderr[-2000:]}"
    return {"out": out, "runs": runs, "argv": argv}


# --- tests ---------------------------------------------------------------------------------------


def test_same_runs_with_2_workers_1_worker_an_existing_cluster_and_one_by_one(sweeps) -> None:
    out = sweeps["out"]
    rows = records(out["workers2"] / "runs.csv")
    assert len(rows) == 8 and {r["status"] for r in rows} == {"ok"}
    assert [(int(r["run"]), r["algorithm"]) for r in rows] == [(i, a) for i in range(4) for a in ("eso_rbf", "ladrc")]
    # Not vacuous: the runs differ (seeds, drawn values, hence RMSE).
    assert len({r["seed"] for r in rows}) == 4 and len({r["plant.m"] for r in rows}) == 4
    assert len({r["rmse_x"] for r in rows}) == 8
    for k in ("workers1", "scheduler", "serial"):
        assert_same_sweep(out["workers2"], out[k])
    # The progress bar (stderr): flights done, rate and time left.
    err = sweeps["runs"]["workers2"].stderr
    assert "8/8 flights" in err and "flight/s" in err
    summary = json.loads((out["workers2"] / "summary.json").read_text())
    assert summary["flights"] == 8 and summary["failed_total"] == 0
    assert set(summary["rmse"]["eso_rbf"]) == {"x", "y", "z", "sum"}
    assert set(summary["rmse"]["eso_rbf"]["x"]) == {"n", "mean", "std", "median", "p95", "worst"}
    c = summary["beats"]["counts"]
    assert c["eso_rbf"]["ladrc"] + c["ladrc"]["eso_rbf"] <= 4
    report = (out["workers2"] / "report.md").read_text()
    assert "rmse_boxplot.png" in report and summary["best_baseline"] == "ladrc"
    assert (out["workers2"] / "eso_rbf_vs_ladrc.png").stat().st_size > 1000


def test_seeds_and_draws_follow_the_documented_rule(sweeps) -> None:
    """Seed and drawn values of run i depend on the base seed, i and the name only."""
    for r in records(sweeps["out"]["workers2"] / "runs.csv"):
        i = int(r["run"])
        d = hashlib.sha256(f"quadsim.sweep seed {BASE_SEED} {i}".encode()).digest()
        assert int(r["seed"]) == int.from_bytes(d[:4], "big") & 0x7FFFFFFF
        for name, lo, hi in (("plant.m", 1.0, 1.4), ("controller.omega_o", 15.0, 25.0)):
            d = hashlib.sha256(f"quadsim.sweep draw {BASE_SEED} {i} {name}".encode()).digest()
            u = (int.from_bytes(d[:8], "big") >> 11) / 2**53
            assert r[name] == repr(lo + (hi - lo) * u)
            assert lo <= float(r[name]) <= hi


def test_the_varied_parameters_reach_the_fmus(sweeps, scenario_file, controller_fmu, plant_fmu) -> None:
    """Each Dask flight is re-flown here, one by one, with the seed and the values its row
    records: the same RMSE to the last bit, the plant reads back the recorded mass, and the
    physics shows it (the ESO sees the plant's mass against the controller's nominal 1.2 kg as
    a vertical disturbance)."""
    sc = S.load(scenario_file)
    g = 9.81
    with CoSimulation(controller_fmu, plant_fmu) as sim:
        for r in records(sweeps["out"]["workers2"] / "runs.csv"):
            m, omega = float(r["plant.m"]), float(r["controller.omega_o"])
            sets = {"plant": {"m": m}, "controller": {"omega_o": omega}}
            cp, pp = sc.parameters(r["algorithm"], int(r["seed"]), sets)
            res = sim.run(
                2.0,
                sc.step,
                controller_params=cp,
                plant_params=pp,
                record_plant=["x_true", "y_true", "z_true", "d_x", "d_y", "d_z"],
                record_controller=["x_d", "y_d", "z_d", "d_hat_x", "d_hat_y", "d_hat_z"],
            )
            assert res.error is None
            assert sim.plant.get("m") == m and sim.controller.get("omega_o") == omega
            assert sim.controller.get("m") == 1.2  # the controller keeps its nominal model
            met = M.compute(res, r["algorithm"], 2.0, sc.step, sc.onset)
            for a in "xyz":
                assert r[f"rmse_{a}"] == repr(met["rmse"][a])
                assert r[f"max_error_{a}"] == repr(met["max_abs_error"][a])
            # Before the onset (0.5 s) the only vertical disturbance is the mass error: with the
            # controller's model a = u1 / 1.2 - g + d, the ESO's d_hat_z tends to g (1 - m / 1.2)
            # (+1.6 m/s2 at m = 1.0, -1.6 at 1.4).
            window = (res.time >= 0.3) & (res.time < 0.5)
            assert abs(np.mean(res["d_hat_z"][window]) - g * (1 - m / 1.2)) < 0.25
        # Not vacuous: with the nominal mass, the last flight's RMSE differs.
        cp, pp = sc.parameters(r["algorithm"], int(r["seed"]), {"controller": {"omega_o": omega}})
        res = sim.run(
            2.0,
            sc.step,
            controller_params=cp,
            plant_params=pp,
            record_plant=["x_true", "y_true", "z_true", "d_x", "d_y", "d_z"],
            record_controller=["x_d", "y_d", "z_d", "d_hat_x", "d_hat_y", "d_hat_z"],
        )
        assert repr(M.compute(res, r["algorithm"], 2.0, sc.step, sc.onset)["rmse"]["z"]) != r["rmse_z"]


@pytest.mark.parametrize(
    "vary",
    [
        "plant.no_such_parameter=1:2",  # not a variable of the plant
        "controller.payload_mass=1:2",  # a plant parameter, not the controller's
        "plant.x_true=0:1",  # an output, not a parameter
        "plant.seed=1:5",  # the sweep sets it
        "plant.payload_model=0:1",  # an enumeration
        "plant.m=0:1.4",  # below the FMU's declared minimum
        "plant.m=1.4:1.0",  # LOW above HIGH
        "plant.m=1.2",  # no range
        "m=1:2",  # no unit
    ],
)
def test_an_unknown_or_unsettable_name_is_refused_before_anything_runs(vary, tmp_path, scenario_file, capsys) -> None:
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", scenario_file, "--runs", "2", "--vary", vary, "--out", str(out)])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0], err
    assert not out.exists()


def test_an_unknown_name_exits_2_from_the_command_line(tmp_path) -> None:
    r = fly_cli("case1", "--runs", 3, "--vary", "plant.mass=1:2", "--out", tmp_path / "out", timeout=60)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "plant.mass" in r.stderr
    assert not (tmp_path / "out").exists()


def test_fmu_errors_and_divergence_are_recorded_and_counted(
    tmp_path, scenario_file, cluster, controller_fmu, plant_fmu
) -> None:
    """An initial roll near 90 degrees (the plant refuses |phi0| >= pi/2 at initialisation) and
    heavy vehicles (which the nominal controller cannot hold up): every flight is in runs.csv
    with its status and message, the summary counts them, and the Dask flights (which make
    fresh instances after an FMU error) match the one-by-one ones."""
    argv = [
        scenario_file,
        "--runs",
        8,
        "--algorithms",
        "eso_rbf",
        "--vary",
        "plant.phi0=1.55:1.59",
        "--vary",
        "plant.m=1:5",
        "--duration",
        1,
        "--seed",
        1,
    ]
    in_process(argv, tmp_path / "serial", controller_fmu, plant_fmu)
    summary = in_process(argv, tmp_path / "dask", controller_fmu, plant_fmu, client=cluster["client"])
    assert_same_sweep(tmp_path / "serial", tmp_path / "dask")
    rows = records(tmp_path / "dask" / "runs.csv")
    assert len(rows) == 8
    status = [r["status"] for r in rows]
    assert {"ok", "fmu_error", "diverged"} <= set(status)
    for r in rows:
        if r["status"] == "fmu_error":
            assert float(r["plant.phi0"]) >= math.pi / 2 and "phi0" in r["message"]
            assert r["rmse_x"] == ""
        elif r["status"] == "diverged":
            assert r["message"].startswith("lost") and float(r["rmse_z"]) > 0
        else:
            assert r["message"] == ""
    f = summary["failed"]["eso_rbf"]
    assert f["fmu_error"] == status.count("fmu_error") and f["diverged"] == status.count("diverged")
    assert f["total"] == summary["failed_total"] == 8 - status.count("ok")
    assert summary["rmse"]["eso_rbf"]["x"]["n"] == status.count("ok")
    assert "fmu_error" in (tmp_path / "dask" / "report.md").read_text()


def test_killed_sweeps_resume_to_the_same_files(tmp_path, scenario_file, cluster) -> None:
    """SIGTERM (graceful: exit 143), then SIGKILL of the whole process group (the LocalCluster's
    workers too) half-way; --resume keeps every row already written and flies only the rest;
    the final files are those of an uninterrupted sweep."""
    argv = [
        scenario_file,
        "--runs",
        60,
        "--algorithms",
        ALGS,
        "--vary",
        "plant.m=1.0:1.4",
        "--duration",
        5,
        "--seed",
        3,
    ]
    out = tmp_path / "killed"
    runs_csv = out / "runs.csv"
    total = 120

    def start_and_kill(extra, at_least, kill):
        p = subprocess.Popen(
            [FLY, "sweep", *map(str, argv), "--out", str(out), *extra],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        deadline = time.monotonic() + 120
        while data_rows(runs_csv) < at_least and p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert p.poll() is None, f"the sweep ended before it could be killed: {p.communicate()[1][-1500:]}"
        kill(p)
        _, err = p.communicate(timeout=60)
        return p.returncode, err

    rc, err = start_and_kill(["--workers", "2"], 10, lambda p: os.kill(p.pid, signal.SIGTERM))
    assert rc == 143 and "--resume" in err, err[-1500:]
    first = data_rows(runs_csv)
    assert 10 <= first < total
    rc, err = start_and_kill(["--workers", "2", "--resume"], first + 10, lambda p: os.killpg(p.pid, signal.SIGKILL))
    assert rc == -signal.SIGKILL
    with open(runs_csv, "rb") as f:
        kept = [line for line in f.read().split(b"\n")[1:] if line]
    assert first + 10 <= len(kept) < total
    r = fly_cli(*argv, "--out", out, "--scheduler", cluster["address"], "--resume")
    assert r.returncode == 0, r.stderr[-2000:]
    already = re.search(r"; (\d+) already in", r.stderr)
    assert already and int(already.group(1)) in (len(kept) - 1, len(kept)), r.stderr[-1500:]
    with open(runs_csv, "rb") as f:
        final = f.read().split(b"\n")
    assert len([x for x in final[1:] if x]) == total
    # Every complete row written before the kill is kept as it was (wall_seconds included):
    # nothing flown twice. (The very last line may have been cut short by the kill.)
    for line in kept[:-1]:
        assert line in final
    ref = tmp_path / "uninterrupted"
    r = fly_cli(*argv, "--out", ref, "--scheduler", cluster["address"])
    assert r.returncode == 0, r.stderr[-2000:]
    assert_same_sweep(out, ref)


def test_resume_refuses_another_sweep_and_a_plain_rerun_refuses_an_existing_dir(sweeps, tmp_path) -> None:
    d = sweeps["out"]["serial"]
    argv = sweeps["argv"]
    r = fly_cli(*argv, "--out", d, "--workers", 1, timeout=60)
    assert r.returncode == 2 and "--resume" in r.stderr and r.stderr.strip().count("\n") == 0
    other = [a if a != "plant.m=1.0:1.4" else "plant.m=1.0:1.5" for a in argv]
    r = fly_cli(*other, "--out", d, "--workers", 1, "--resume", timeout=60)
    assert r.returncode == 2 and "another sweep" in r.stderr and r.stderr.strip().count("\n") == 0


def test_chunks_are_guided_and_end_in_single_flights() -> None:
    """A sweep's tasks shrink as the batch drains: every task holds at most half of the flights
    left per worker thread (so the others still have at least as much to fly while it runs), at
    most CHUNK_MAX, at least one; the last ones are single flights; together they are every
    flight once. (Equal tasks of 7 flights left one of 2 workers up to a whole task idle at the end
    of a 120-flight batch; the cap of 8 with two tasks per thread once a fifth of it.)"""
    from quadsim.sweep import run as W

    for threads in (1, 2, 3, 4, 8):
        for flights in range(0, 400):
            sizes = W.chunk_sizes(flights, threads)
            assert sum(sizes) == flights
            left = flights
            for size in sizes:
                assert 1 <= size <= W.CHUNK_MAX
                assert size <= max(1, left // (2 * threads)), (flights, threads, sizes)
                left -= size
            assert sizes == sorted(sizes, reverse=True)
            if flights:
                assert sizes[-1] == 1
    assert W.chunk_sizes(120, 2) == [8] * 12 + [6, 4, 3, 2, 2] + [1] * 7


def test_local_cluster_workers_keep_mallocs_adaptive_threshold_and_quiet_housekeeping() -> None:
    """The sweep's LocalCluster passes its configuration to the workers: no
    MALLOC_TRIM_THRESHOLD_ (Dask's 65536 cost 7 % of every flight: quadsim.sweep.run.WORKER_ENVIRON),
    one-thread numerics, and the housekeeping intervals of QUIET_CLUSTER."""
    from distributed import Client

    from quadsim.sweep import run as W

    cl = W.local_cluster(1)
    try:
        with Client(cl, set_as_default=False) as c:

            def probe():
                import os

                import dask

                return (
                    os.environ.get("MALLOC_TRIM_THRESHOLD_"),
                    os.environ.get("OMP_NUM_THREADS"),
                    dask.config.get("distributed.admin.tick.interval"),
                )

            assert list(c.run(probe).values()) == [(None, "1", W.QUIET_CLUSTER["distributed.admin.tick.interval"])]
            assert (
                c.run_on_scheduler(lambda dask_scheduler: dask_scheduler.periodic_callbacks["tick"].callback_time)
                == 1000
            )
    finally:
        cl.close()
    assert "MALLOC_TRIM_THRESHOLD_" not in os.environ  # nor in ours, for pools started after it
