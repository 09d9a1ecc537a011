"""A new law reaches every tool by itself: in a copy of the tree, the PD law of
``tests/python/new_law/pd.rs`` is added the way docs/guide/adding-a-controller.md says -- its
file, its ``pub mod`` line and its registry row, with the value references ``fmutool next-vr``
prints, and no other file edited -- then ``fmutool xml`` regenerates what is generated, the FMUs
are built, and the law is found in the model description (with its tuning boxes), in the
generated algorithm lists of the docs, and flown by ``scripts/fly run``, ``tune`` and
``compare``.

The copy lives in ``target/new-law/tree`` and builds into ``target/new-law/target`` (the
dev profile without debug information, host only): files whose content did not change keep
their time stamps, so a second run rebuilds only what changed (about 10 s in all, the flights
included; the first build, dependencies and all, takes 3 CPU-minutes). Nothing of the project's
own tree or build is touched.
"""

from __future__ import annotations

import json
import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest

from quadsim import build, modeldesc

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
WORK = ROOT / "target" / "new-law"
TREE = WORK / "tree"
TARGET = WORK / "target"
LAW = "pd"
LAW_FILE = HERE / "new_law" / f"{LAW}.rs"
ROW = '{index} Pd "pd" "baseline", pd: super::pd::PdParams => super::pd::Pd::new, "PD with the reference\'s acceleration as feed-forward.";'
BOXES = [
    {"name": "pd_kp", "low": 0.5, "high": 40.0, "log": True},
    {"name": "pd_kd", "low": 1.0, "high": 20.0, "log": True},
    {"name": "pd_observer_omega", "low": 5.0, "high": 100.0, "log": False},
]
"""The boxes ``pd.rs`` declares (``.tune_log``, ``.tune_linear``), as ``tune`` writes them."""

EXISTING = modeldesc.algorithm_names(str(ROOT / "modelDescription" / "QuadrotorController.xml"))
"""The project's own laws, in the registry's order."""

HAND_EDITED = {"src/control/pd.rs", "src/control/mod.rs", "src/control/algorithms.rs"}
"""The law's file, its ``pub mod`` line and its registry row: the only files written by hand."""


def run(cmd, cwd, env=None, timeout=900) -> subprocess.CompletedProcess:
    r = subprocess.run(
        [str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert r.returncode == 0, f"{' '.join(map(str, cmd))}: exit {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


def write_if_changed(path: pathlib.Path, data: bytes, mode: int | None = None) -> None:
    """Writes ``data`` unless ``path`` holds it already: an unchanged file keeps its time stamp,
    so cargo does not rebuild it; a changed one gets a new time stamp, so cargo does."""
    if not (path.exists() and path.read_bytes() == data):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    if mode is not None:
        os.chmod(path, mode)


def sync_tree() -> list[str]:
    """TREE = the project's tracked files as they are in the working tree; returns their paths."""
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    files = [f for f in out.decode().split("\0") if f and (ROOT / f).is_file()]
    keep = set(files)
    for dirpath, _, names in os.walk(TREE):
        for n in names:
            rel = os.path.relpath(os.path.join(dirpath, n), TREE)
            if rel not in keep and not rel.startswith(("build" + os.sep, ".venv")):
                os.remove(os.path.join(dirpath, n))
    for f in files:
        write_if_changed(TREE / f, (ROOT / f).read_bytes(), (ROOT / f).stat().st_mode)
    if not (TREE / ".venv").exists():
        (TREE / ".venv").symlink_to((ROOT / ".venv").resolve())
    return files


def free_reals(n: int) -> list[int]:
    """``n`` free Real value references of the controller, as ``fmutool next-vr`` prints them."""
    r = run(["cargo", "run", "-q", "--release", "-p", "fmutool", "--", "next-vr"], ROOT)
    controller = r.stdout.split("QuadrotorPlant")[0]
    m = re.search(r"Real\s+next (\d+)", controller)
    assert m, r.stdout
    return [int(m.group(1)) + k for k in range(n)]


def add_law() -> None:
    """The law's file, its ``pub mod`` line and its registry row, in TREE."""
    kp, kd, omega = free_reals(3)
    text = LAW_FILE.read_text()
    for key, vr in (("@REAL_KP@", kp), ("@REAL_KD@", kd), ("@REAL_OMEGA@", omega)):
        text = text.replace(key, str(vr))
    assert "@" not in re.sub(r"//.*", "", text), "a value reference left unfilled"
    write_if_changed(TREE / "src/control/pd.rs", text.encode())

    mod = (ROOT / "src/control/mod.rs").read_text()
    assert f"pub mod {LAW};" not in mod
    lines = mod.splitlines(keepends=True)
    last = max(i for i, line in enumerate(lines) if line.startswith("pub mod "))
    lines.insert(last + 1, f"pub mod {LAW};\n")
    write_if_changed(TREE / "src/control/mod.rs", "".join(lines).encode())

    reg = (ROOT / "src/control/algorithms.rs").read_text()
    rows = list(re.finditer(r'^    (\d+) \w+ "\w+" "\w+", .*;\n', reg, re.M))
    assert rows, "no registry rows found"
    at = rows[-1].end()
    row = "    " + ROW.format(index=max(int(m.group(1)) for m in rows) + 1) + "\n"
    write_if_changed(TREE / "src/control/algorithms.rs", (reg[:at] + row + reg[at:]).encode())


def differing(files: list[str]) -> set[str]:
    """The files of TREE that differ from the project's (or are new)."""
    out = set()
    for dirpath, _, names in os.walk(TREE):
        for n in names:
            rel = os.path.relpath(os.path.join(dirpath, n), TREE)
            if rel.startswith(("build" + os.sep, ".venv")) or "__pycache__" in rel:
                continue
            if rel not in files or (TREE / rel).read_bytes() != (ROOT / rel).read_bytes():
                out.add(rel)
    return out


def fly(*args) -> subprocess.CompletedProcess:
    return run([TREE / "scripts" / "fly", *args], TREE)


def short_copy(tmp_path: pathlib.Path, name: str, duration: float, onset: float) -> str:
    d = json.loads((TREE / "scripts/quadsim/scenarios" / f"{name}.json").read_text())
    d.update(duration=duration, onset=onset)
    if "push_window" in d["plant"]:
        d["plant"]["push_window"] = duration - onset
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(d))
    return str(path)


@pytest.fixture(scope="module")
def tree() -> list[str]:
    """TREE with the law added, its generated files regenerated and its FMUs built; returns the
    project's file list."""
    files = sync_tree()
    add_law()
    env = {**os.environ, "CARGO_TARGET_DIR": str(TARGET)}
    # without debug information: a first build (the dependencies too) takes half the time
    run(["cargo", "build", "-q", "--config", "profile.dev.debug=0", "-p", "fmutool", "-p", "quadrotor_controller_fmu",
         "-p", "quadrotor_plant_fmu", "-p", "quadrotor_controller_fmu3", "-p", "quadrotor_plant_fmu3"], TREE, env)  # fmt: skip
    fmutool = TARGET / "debug" / "fmutool"
    run([fmutool, "xml"], TREE, env)
    run([fmutool, "package", "--lib-dir", f"linux64={TARGET / 'debug'}", "--out", TREE / "build" / "fmu"], TREE, env)
    run([fmutool, "package3", "--lib-dir", f"x86_64-linux={TARGET / 'debug'}", "--out", TREE / "build" / "fmu" / "fmi3"], TREE, env)  # fmt: skip
    # the master's native stepping loop knows no model: the project's own, stamped after the sources
    (TREE / "build" / "lib").mkdir(parents=True, exist_ok=True)
    shutil.copyfile(build.NATIVE_LOOP, TREE / "build" / "lib" / os.path.basename(build.NATIVE_LOOP))
    assert build.stale_reason(str(TREE)) is None, build.stale_reason(str(TREE))
    return files


def test_only_the_laws_file_and_its_two_lines_are_written_by_hand(tree):
    changed = differing(tree)
    generated = {
        "modelDescription/QuadrotorController.xml",
        "modelDescription/fmi3/QuadrotorController.xml",
        "modelDescription/QuadrotorController.vrs",
        "ARCHITECTURE.md",
        "docs/controller.md",
    }
    assert changed - generated == HAND_EDITED, sorted(changed)
    assert generated <= changed, sorted(generated - changed)
    for f in ("src/control/mod.rs", "src/control/algorithms.rs"):
        old, new = (ROOT / f).read_text().splitlines(), (TREE / f).read_text().splitlines()
        assert len(new) == len(old) + 1 and [line for line in new if line not in old] != [], f


def test_the_law_is_in_the_model_description_and_the_docs(tree):
    from fmpy.validation import validate_fmu

    fmu = TREE / "build" / "fmu" / "QuadrotorController.fmu"
    assert validate_fmu(str(fmu)) == []
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml").decode()
        html = z.read("documentation/index.html").decode()
    assert xml == (TREE / "modelDescription/QuadrotorController.xml").read_text()
    listed = ", ".join([*EXISTING, LAW]) + ", each a law of its own"
    assert f'<Item name="pd" value="{len(EXISTING) + 1}"' in xml and listed in xml
    assert '<Tuning group="pd" low="0.5" high="40.0" log="true"/>' in xml
    assert '<Tuning group="pd" low="5.0" high="100.0" log="false"/>' in xml
    vrs = (TREE / "modelDescription/QuadrotorController.vrs").read_text()
    assert all(re.search(rf"\b{name}\b", vrs) for name in ("pd_kp", "pd_kd", "pd_observer_omega")), vrs[-400:]
    assert listed in html and "<code>pd_<wbr>kp</code>" in html
    arch = (TREE / "ARCHITECTURE.md").read_text()
    assert "| `pd` | PD with the reference's acceleration as feed-forward. |" in arch
    assert f"`{EXISTING[-1]}` and `pd`" in (TREE / "docs/controller.md").read_text()


def test_the_law_flies_through_run_tune_and_compare(tree, tmp_path):
    case1 = short_copy(tmp_path, "case1", duration=2.0, onset=1.0)
    listed = fly("list")
    assert re.search(r"\bpd\b", listed.stdout), listed.stdout

    fly("run", case1, "--algorithms", "pd", "--out", tmp_path / "run", "--no-figures", "--quiet")
    assert "pd" in (tmp_path / "run" / "report.md").read_text()

    train = short_copy(tmp_path, "train_hover_gusts", duration=1.5, onset=0.5)
    tune = tmp_path / "tune"
    fly("tune", LAW, "--train", train, "--seeds", 1, "--budget", 2, "--workers", 0, "--out", tune, "--quiet")
    doc = json.loads((tune / "pd.json").read_text())
    assert doc["search_space"] == BOXES
    assert len((tune / "pd.trials.csv").read_text().splitlines()) == 1 + 2

    r = fly("compare", "--scenarios", case1, "--algorithms", LAW, "--seeds", 1, "--workers", 0,
            "--out", tmp_path / "compare", "--no-figures", "--quiet")  # fmt: skip
    said = [line for line in r.stderr.splitlines() if "no tuned gains for pd" in line]
    assert len(said) == 1 and "its defaults" in said[0], r.stderr
    comparison = json.loads((tmp_path / "compare" / "comparison.json").read_text())
    assert comparison["algorithms"] == [LAW], comparison.get("algorithms")
