"""The FMUs' Windows binaries under Wine and their Linux binaries natively, driven by one small
FMI 2.0 importer of our own (``tests/wine/importer.c``), for ``tests/python/test_wine.py``.

* :func:`build` compiles the importer from the same source for ``x86_64-windows-gnu`` and
  ``x86_64-linux-gnu`` with zig (the ``ziglang`` package of the .venv), against the FMI 2.0
  headers that fmpy ships, and the test-only stand-in ``bcryptprimitives.dll``
  (``tests/wine/bcryptprimitives.c``: Wine 8 lacks the ``ProcessPrng`` that Rust's standard
  library imports) beside the Windows importer.
* :func:`unpack` extracts an FMU archive; its libraries are taken from the archive's
  ``binaries/win64/`` and ``binaries/linux64/``.
* :func:`check_spec` and :func:`loop_spec` write the importer's input files: the start values
  (value reference, type, exact value) come from the project's own scenarios
  (:mod:`quadsim.scenarios`), the connections are made by equal names as in
  :mod:`quadsim.master`.
* :class:`Wine` runs a Windows program in a prefix of its own (``WINEDEBUG=-all``).

Run as a program, it flies the closed loop on both platforms and prints every final value that
differs::

    .venv/bin/python tests/python/wine_harness.py [--scenario case2_realistic] [--duration 5]
"""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import shutil
import struct
import subprocess
import sys
import time
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

ROOT = pathlib.Path(__file__).resolve().parents[2]
if str(ROOT / "scripts") not in sys.path:
    sys.path.insert(0, str(ROOT / "scripts"))

import fmpy  # noqa: E402
from fmpy.model_description import ModelDescription, read_model_description  # noqa: E402

from quadsim import scenarios  # noqa: E402

SOURCES = ROOT / "tests" / "wine"
IMPORTER_C = SOURCES / "importer.c"
STAND_IN_C = SOURCES / "bcryptprimitives.c"
BUILD_DIR = ROOT / "build" / "wine"
"""The Wine prefix (``prefix/``) lives here, so that only the first run creates it."""
FMU_DIR = ROOT / "build" / "fmu"

PLATFORMS = ("win64", "linux64")
LIBRARY_SUFFIX = {"win64": ".dll", "linux64": ".so"}
ZIG_TARGET = {"win64": "x86_64-windows-gnu", "linux64": "x86_64-linux-gnu"}
STAND_IN = "bcryptprimitives.dll"

WINE_DLL_OVERRIDES = "mscoree,mshtml=d;bcryptprimitives=n"
"""No Mono or Gecko installation in a new prefix; the stand-in ``bcryptprimitives.dll`` beside
the importer, never a built-in one."""

FLIGHT_DURATION = 5.0
"""s: the closed loop's flight, at the scenario's communication step (1 ms)."""
FLIGHT_ONSET = 2.5
"""s: the disturbance onset, moved into the flight (the scenarios' 25 s is after its end), so
that the second half is flown with the paper's payload signals and wind."""
CHECK_STEPS = 1000
CHECK_STEP = 1e-3
CHECK_SCENARIO = "case2_realistic"
CHECK_INPUTS = {
    "plant": {"u1": 12.0, "u2": 0.01, "u3": -0.01, "u4": 0.001},
    "controller": {"x": 0.1, "y": -0.1, "z": 0.05, "phi": 0.01, "psi_dot": -0.02},
}
"""The inputs set before every step of the single-FMU checks (the others: their start values)."""


class HarnessError(RuntimeError):
    """A tool is missing or a build failed (one-line message)."""


def bits(x: float) -> str:
    """The 16 hexadecimal digits of a double's IEEE 754 bits (the importer's number format)."""
    return f"{struct.unpack('<Q', struct.pack('<d', float(x)))[0]:016x}"


def from_bits(s: str) -> float:
    return float(struct.unpack("<d", struct.pack("<Q", int(s, 16)))[0])


def windows_path(path: pathlib.Path | str) -> str:
    """The path as a Windows program under Wine sees it (drive Z: is the root directory)."""
    return "Z:" + str(pathlib.Path(path).resolve()).replace("/", "\\")


# ---- building -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tools:
    importer: dict[str, pathlib.Path]
    """The importer per platform (``win64``: importer.exe with the stand-in beside it)."""
    build_seconds: float


def fmi_headers() -> pathlib.Path:
    """The FMI 2.0 C headers that fmpy ships (fmi2FunctionTypes.h, fmi2TypesPlatform.h)."""
    path = pathlib.Path(fmpy.__file__).parent / "c-code"
    if not (path / "fmi2FunctionTypes.h").is_file():
        raise HarnessError(f"the FMI 2.0 headers are missing from fmpy: {path}/fmi2FunctionTypes.h does not exist.")
    return path


def zig_cc(target: str, args: Sequence[str]) -> None:
    """``python -m ziglang cc -target TARGET ARGS``; HarnessError with zig's output on failure."""
    cmd = [sys.executable, "-m", "ziglang", "cc", "-target", target, *args]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise HarnessError(f"zig failed ({done.returncode}): {' '.join(cmd)}\n{done.stdout}{done.stderr}")


def build(out: pathlib.Path) -> Tools:
    """Compiles the importer for both platforms and the stand-in DLL into ``out``:
    ``out/win64/importer.exe``, ``out/win64/bcryptprimitives.dll``, ``out/linux64/importer``."""
    t0 = time.perf_counter()
    common = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-I", str(fmi_headers())]
    win = out / "win64"
    lin = out / "linux64"
    win.mkdir(parents=True, exist_ok=True)
    lin.mkdir(parents=True, exist_ok=True)
    zig_cc(ZIG_TARGET["win64"], [*common, "-o", str(win / "importer.exe"), str(IMPORTER_C)])
    zig_cc(ZIG_TARGET["linux64"], [*common, "-o", str(lin / "importer"), str(IMPORTER_C), "-ldl"])
    zig_cc(
        ZIG_TARGET["win64"],
        ["-std=c99", "-O2", "-Wall", "-Werror", "-shared", "-o", str(win / STAND_IN), str(STAND_IN_C), "-ladvapi32"],
    )
    return Tools(
        importer={"win64": win / "importer.exe", "linux64": lin / "importer"}, build_seconds=time.perf_counter() - t0
    )


# ---- Wine -----------------------------------------------------------------------------------


def find_wine() -> str | None:
    """The 64-bit Wine loader: ``wine64`` or ``wine`` on the PATH, or Debian's /usr/lib/wine/wine64."""
    for name in ("wine64", "wine"):
        path = shutil.which(name)
        if path:
            return path
    debian = "/usr/lib/wine/wine64"
    return debian if os.access(debian, os.X_OK) else None


@dataclass
class Wine:
    loader: str
    prefix: pathlib.Path
    boot_seconds: float = 0.0

    def env(self) -> dict[str, str]:
        env = dict(os.environ)
        env.update(WINEPREFIX=str(self.prefix), WINEDEBUG="-all", WINEDLLOVERRIDES=WINE_DLL_OVERRIDES)
        env.pop("DISPLAY", None)
        return env

    def wineserver(self, *args: str, timeout: float = 120.0) -> None:
        """Runs ``wineserver ARGS`` for this prefix (``-w``: wait until it has exited, which is
        when it has written the registry; ``-k``: kill it), when a wineserver is installed."""
        server = shutil.which("wineserver") or next(
            (p for p in ("/usr/lib/wine/wineserver64", "/usr/lib/wine/wineserver") if os.access(p, os.X_OK)), None
        )
        if server is not None:
            subprocess.run([server, *args], env=self.env(), capture_output=True, timeout=timeout)

    def boot(self, timeout: float = 300.0) -> None:
        """Creates the prefix when it is new (``wineboot --init``; the first start of Wine in it
        takes tens of seconds). A first attempt that fails (Wine 8 now and then cannot load
        kernel32.dll into a prefix it is still creating, status 53) is retried once in a fresh
        prefix; both attempts' messages are in the error."""
        if (self.prefix / "system.reg").is_file() and (self.prefix / "dosdevices" / "z:").exists():
            return
        t0 = time.perf_counter()
        failures = []
        for attempt in (1, 2):
            self.prefix.mkdir(parents=True, exist_ok=True)
            done = subprocess.run(
                [self.loader, "wineboot", "--init"], env=self.env(), capture_output=True, text=True, timeout=timeout
            )
            self.wineserver("-w", timeout=timeout)
            if done.returncode == 0 and (self.prefix / "system.reg").is_file():
                break
            failures.append(f"attempt {attempt}: status {done.returncode}: {done.stderr.strip()[-1000:]}")
            self.wineserver("-k")
            shutil.rmtree(self.prefix, ignore_errors=True)
        else:
            raise HarnessError(f"wineboot --init in {self.prefix} failed twice: " + " | ".join(failures))
        self.boot_seconds = time.perf_counter() - t0
        z = self.prefix / "dosdevices" / "z:"
        if not z.exists() or z.resolve() != pathlib.Path("/"):
            raise HarnessError(f"the Wine prefix {self.prefix} has no drive Z: for the root directory ({z}).")


# ---- FMUs and the importer's input ----------------------------------------------------------


@dataclass(frozen=True)
class Unpacked:
    archive: pathlib.Path
    directory: pathlib.Path
    md: ModelDescription

    @property
    def identifier(self) -> str:
        return str(self.md.coSimulation.modelIdentifier)

    def member(self, platform: str) -> str:
        return f"binaries/{platform}/{self.identifier}{LIBRARY_SUFFIX[platform]}"

    def library(self, platform: str) -> pathlib.Path | None:
        path = self.directory / self.member(platform)
        return path if path.is_file() else None

    def variable(self, name: str):
        for v in self.md.modelVariables:
            if v.name == name:
                return v
        raise KeyError(f"the {self.md.modelName} FMU has no variable {name!r}")

    def names(self, causality: str, type_: str | None = None) -> list[str]:
        return [
            v.name for v in self.md.modelVariables if v.causality == causality and (type_ is None or v.type == type_)
        ]

    def real_outputs(self) -> list[int]:
        return [int(v.valueReference) for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]

    def name_of_real(self, vr: int) -> str:
        for v in self.md.modelVariables:
            if v.type == "Real" and int(v.valueReference) == vr:
                return str(v.name)
        raise KeyError(f"the {self.md.modelName} FMU has no Real variable with value reference {vr}")


def unpack(archive: pathlib.Path | str, into: pathlib.Path) -> Unpacked:
    archive = pathlib.Path(archive)
    into.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(archive) as z:
        z.extractall(into)
    return Unpacked(archive=archive, directory=into, md=read_model_description(str(archive)))


def archive_members(archive: pathlib.Path | str) -> list[str]:
    with zipfile.ZipFile(archive) as z:
        return z.namelist()


def start_values(fmu: Unpacked, values: Mapping[str, object]) -> list[tuple[str, int, str]]:
    """(type letter, value reference, value as the importer reads it) of each named value, in
    order: Real as its bits, Integer and Enumeration (item name or value) in decimal, Boolean 0/1."""
    out: list[tuple[str, int, str]] = []
    for name, value in values.items():
        v = fmu.variable(name)
        vr = int(v.valueReference)
        if v.type == "Real":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{name} is a Real; {value!r} is not a number")
            out.append(("R", vr, bits(float(value))))
        elif v.type == "Enumeration":
            items = {i.name: int(i.value) for i in v.declaredType.items}
            if isinstance(value, str):
                if value not in items:
                    raise ValueError(f"{name} = {value!r} is not one of {', '.join(items)}")
                out.append(("I", vr, str(items[value])))
            else:
                out.append(("I", vr, str(int(value))))  # type: ignore[call-overload]
        elif v.type == "Integer":
            out.append(("I", vr, str(int(value))))  # type: ignore[call-overload]
        elif v.type == "Boolean":
            out.append(("B", vr, "1" if value else "0"))
        else:
            raise ValueError(f"{name}: start values of type {v.type} are not supported")
    return out


def scenario_parameters(
    name: str, onset: float | None = None, algorithm: str = scenarios.PAPER_METHOD
) -> tuple[dict, dict]:
    """(controller, plant) parameters of the scenario flown with ``algorithm`` (the paper's
    controller unless named), as :mod:`quadsim.runner` flies it; ``onset`` moves the
    disturbance onset (``--onset``)."""
    sc = scenarios.load(name)
    if onset is not None:
        sc.onset = onset
    return sc.parameters(algorithm)


def resources_uri(fmu: Unpacked, platform: str) -> str:
    path = fmu.directory / "resources"
    if platform == "win64":
        return "file:///" + windows_path(path).replace("\\", "/")
    return path.resolve().as_uri()


def library_path(fmu: Unpacked, platform: str) -> str:
    lib = fmu.library(platform)
    if lib is None:
        raise HarnessError(f"{fmu.archive} has no {fmu.member(platform)}.")
    return windows_path(lib) if platform == "win64" else str(lib.resolve())


def fmu_lines(label: str, fmu: Unpacked, platform: str, values: Mapping[str, object]) -> list[str]:
    lines = [
        f"fmu {label} {fmu.md.guid}",
        f"library {library_path(fmu, platform)}",
        f"resources {resources_uri(fmu, platform)}",
    ]
    lines += [f"start {t} {vr} {v}" for t, vr, v in start_values(fmu, values)]
    lines += [f"output {vr}" for vr in fmu.real_outputs()]
    return lines


def run_line(start: float, step: float, n: int) -> str:
    return f"run {bits(start)} {bits(step)} {n}"


def _bad_bound(v) -> float | None:
    """A value outside a Real's declared range, or None when it declares none."""
    if v.max is not None:
        hi = float(v.max)
        return hi + abs(hi) + 1.0
    if v.min is not None:
        lo = float(v.min)
        return lo - abs(lo) - 1.0
    return None


def check_spec(label: str, fmu: Unpacked, platform: str, values: Mapping[str, object]) -> str:
    """The input of ``importer check``: the FMU with ``values`` as start values, its Real inputs
    (:data:`CHECK_INPUTS`, else the start value), and the variables of the refused calls: the
    first Real parameter with a declared range (and a value outside it), the first fixed Real
    parameter (its start value), the first Enumeration parameter (its start item and the largest
    item + 1) and the first Integer parameter with a range (a value outside it)."""
    lines = fmu_lines(label, fmu, platform, values)
    given = CHECK_INPUTS.get(label, {})
    for name in fmu.names("input", "Real"):
        v = fmu.variable(name)
        lines.append(f"input {v.valueReference} {bits(float(given.get(name, float(v.start))))}")
    params = [v for v in fmu.md.modelVariables if v.causality == "parameter"]
    ranged = next((v for v in params if v.type == "Real" and _bad_bound(v) is not None), None)
    if ranged is not None:
        lines.append(f"range {ranged.valueReference} {bits(_bad_bound(ranged) or 0.0)}")
    fixed = next((v for v in params if v.type == "Real" and v.variability == "fixed" and v.start is not None), None)
    if fixed is not None:
        lines.append(f"fixed {fixed.valueReference} {bits(float(fixed.start))}")
    enum = next((v for v in params if v.type == "Enumeration"), None)
    if enum is not None:
        items = [int(i.value) for i in enum.declaredType.items]
        lines.append(f"enum {enum.valueReference} {int(enum.start)} {max(items) + 1}")
    integer = next((v for v in params if v.type == "Integer" and (v.max is not None or v.min is not None)), None)
    if integer is not None:
        bad = int(integer.max) + 1 if integer.max is not None else int(integer.min) - 1
        lines.append(f"integer {integer.valueReference} {bad}")
    lines.append(run_line(0.0, CHECK_STEP, CHECK_STEPS))
    return "\n".join(lines) + "\n"


def connections(controller: Unpacked, plant: Unpacked) -> tuple[list[str], list[str]]:
    """(plant outputs -> controller inputs, controller outputs -> plant inputs) by equal names,
    in the order of :class:`quadsim.master.CoSimulation`."""
    p_out = plant.names("output")
    c_out = controller.names("output")
    to_controller = [n for n in controller.names("input") if n in p_out]
    to_plant = [n for n in plant.names("input") if n in c_out]
    return to_controller, to_plant


def loop_spec(
    controller: Unpacked,
    plant: Unpacked,
    platform: str,
    controller_values: Mapping[str, object],
    plant_values: Mapping[str, object],
    duration: float,
    step: float,
) -> str:
    """The input of ``importer loop``: both FMUs with their start values, the connections by
    name, ``round(duration / step)`` steps from t = 0, every Real output printed at the end."""
    lines = fmu_lines("controller", controller, platform, controller_values)
    lines += fmu_lines("plant", plant, platform, plant_values)
    to_controller, to_plant = connections(controller, plant)
    lines += [
        f"connect plant {plant.variable(n).valueReference} controller {controller.variable(n).valueReference}"
        for n in to_controller
    ]
    lines += [
        f"connect controller {controller.variable(n).valueReference} plant {plant.variable(n).valueReference}"
        for n in to_plant
    ]
    lines.append(run_line(0.0, step, int(round(duration / step))))
    return "\n".join(lines) + "\n"


# ---- running the importer -------------------------------------------------------------------


@dataclass
class Run:
    command: list[str]
    returncode: int
    stdout: str
    stderr: str
    seconds: float
    checks: list[tuple[bool, str]] = field(default_factory=list)
    reals: dict[tuple[str, int], str] = field(default_factory=dict)
    """(fmu, value reference) -> the final value's bits."""
    summary: tuple[int, int] | None = None

    @property
    def failed(self) -> list[str]:
        return [text for ok, text in self.checks if not ok]

    def describe(self) -> str:
        tail = self.stderr.strip().splitlines()[-20:]
        return (
            f"`{' '.join(self.command)}` exited with status {self.returncode} after {self.seconds:.1f} s; "
            f"summary {self.summary}; failed checks: {self.failed or 'none'}; stderr (last lines): {tail}"
        )


def parse(run: Run) -> Run:
    for line in run.stdout.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] in ("ok", "fail"):
            run.checks.append((parts[0] == "ok", line.split(" ", 1)[1].strip()))
        elif parts[0] == "real" and len(parts) == 5:
            run.reals[(parts[1], int(parts[3]))] = parts[4]
        elif parts[0] == "summary" and len(parts) == 3:
            run.summary = (int(parts[1]), int(parts[2]))
    return run


def run_importer(
    tools: Tools, platform: str, mode: str, spec: str, workdir: pathlib.Path, wine: Wine | None, timeout: float = 300.0
) -> Run:
    """Writes ``spec`` to ``workdir/<mode>-<platform>.txt`` and runs the importer of ``platform``
    on it (under ``wine`` for win64)."""
    workdir.mkdir(parents=True, exist_ok=True)
    spec_path = workdir / f"{mode}-{platform}-{len(list(workdir.iterdir()))}.txt"
    spec_path.write_text(spec)
    exe = tools.importer[platform]
    if platform == "win64":
        if wine is None:
            raise HarnessError("running the Windows importer needs Wine.")
        cmd = [wine.loader, str(exe), mode, windows_path(spec_path)]
        env = wine.env()
    else:
        cmd = [str(exe), mode, str(spec_path)]
        env = dict(os.environ)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=exe.parent, timeout=timeout)
    return parse(Run(cmd, done.returncode, done.stdout, done.stderr, time.perf_counter() - t0))


def final_state(run: Run, controller: Unpacked, plant: Unpacked) -> dict[str, str]:
    """``{"plant.x": bits, "controller.u1": bits, ...}``: every Real output after the last step."""
    fmus = {"controller": controller, "plant": plant}
    return {f"{label}.{fmus[label].name_of_real(vr)}": b for (label, vr), b in run.reals.items()}


def differences(a: Mapping[str, str], b: Mapping[str, str]) -> list[tuple[str, float, float]]:
    """(name, value in a, value in b) of every entry whose bits differ (or that one side lacks)."""
    out = []
    for name in sorted(set(a) | set(b)):
        if a.get(name) != b.get(name):
            out.append(
                (name, from_bits(a[name]) if name in a else math.nan, from_bits(b[name]) if name in b else math.nan)
            )
    return out


def describe_differences(diffs: Sequence[tuple[str, float, float]], left: str, right: str, limit: int = 60) -> str:
    lines = [
        f"{name}: {left} {x!r} ({bits(x)}), {right} {y!r} ({bits(y)}), difference {y - x:.3e}"
        for name, x, y in diffs[:limit]
    ]
    if len(diffs) > limit:
        lines.append(f"... and {len(diffs) - limit} more")
    return "\n".join(lines)


# ---- the program ------------------------------------------------------------------------------


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="Flies the closed loop of both FMUs' Windows binaries under Wine and their Linux binaries, and prints the final values that differ."
    )
    ap.add_argument(
        "--fmu-dir",
        default=str(FMU_DIR),
        help="the directory of QuadrotorController.fmu and QuadrotorPlant.fmu (default: build/fmu)",
    )
    ap.add_argument("--scenario", action="append", help="a scenario (repeatable; default: case2 and case2_realistic)")
    ap.add_argument("--duration", type=float, default=FLIGHT_DURATION, help="s (default: %(default)s)")
    ap.add_argument("--onset", type=float, default=FLIGHT_ONSET, help="the disturbance onset, s (default: %(default)s)")
    args = ap.parse_args(argv)
    work = BUILD_DIR / "run"
    shutil.rmtree(work, ignore_errors=True)
    tools = build(work / "tools")
    loader = find_wine()
    if loader is None:
        print(
            "wine_harness: neither wine64 nor wine is installed (scripts/test installs Debian's wine64).",
            file=sys.stderr,
        )
        return 1
    wine = Wine(loader, BUILD_DIR / "prefix")
    wine.boot()
    fmu_dir = pathlib.Path(args.fmu_dir)
    controller = unpack(fmu_dir / "QuadrotorController.fmu", work / "controller")
    plant = unpack(fmu_dir / "QuadrotorPlant.fmu", work / "plant")
    status = 0
    for name in args.scenario or ["case2", "case2_realistic"]:
        cp, pp = scenario_parameters(name, args.onset)
        states = {}
        for platform in PLATFORMS:
            spec = loop_spec(controller, plant, platform, cp, pp, args.duration, scenarios.load(name).step)
            run = run_importer(tools, platform, "loop", spec, work / "specs", wine)
            if run.returncode != 0 or run.failed:
                print(f"{name} {platform}: {run.describe()}", file=sys.stderr)
                return 1
            states[platform] = final_state(run, controller, plant)
            print(f"{name} {platform}: {run.seconds:.2f} s")
        diffs = differences(states["linux64"], states["win64"])
        print(f"{name}: {len(diffs)} of {len(states['linux64'])} final values differ (win64 - linux64)")
        if diffs:
            status = 1
            print(describe_differences(diffs, "linux64", "win64", limit=len(diffs)))
    return status


if __name__ == "__main__":
    sys.exit(main())
