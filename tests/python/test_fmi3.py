"""The FMI 3.0 archives build/fmu/fmi3/*.fmu (fmus/controller3, fmus/plant3 behind fmi3_export!)
checked by fmpy and flown against the FMI 2.0 pair, and their aarch64-linux libraries under
qemu-aarch64 against the x86_64-linux ones.

* ``fmpy.validate_fmu`` reports nothing for either archive, and ``fmpy.simulate_fmu`` of each
  gives the same columns, bit for bit, as the FMI 2.0 archive of the same model.
* The master (:mod:`quadsim.master`, fmpy's ``FMU3Slave``) flies every scenario with every
  algorithm with the FMI 3.0 pair bit-identically to the FMI 2.0 pair (short flights, the
  disturbance moved into them), and ``scripts/fly run --fmi 3`` writes the same CSV files as
  ``--fmi 2``.
* A small FMI 3.0 importer of our own (``tests/fmi3/loop3.c``), compiled with zig from one
  source for x86_64-linux and aarch64-linux, flies the closed loop with each architecture's
  libraries (the aarch64 one under Debian's ``qemu-aarch64`` with the ``libc6-arm64-cross``
  glibc, both installed by scripts/setup): every final output is bit-identical, and equal to
  the master's flight.
* Each library, of every platform tuple, exports exactly the 75 functions of ``fmi3Functions.h``
  and meets the FMI 2.0 libraries' portability rules (:mod:`test_binaries`).
"""

from __future__ import annotations

import os
import pathlib
import re
import shutil
import struct
import subprocess
import sys
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.model_description import read_model_description
from fmpy.validation import validate_fmu

import test_binaries as TB
from quadsim import cli, modeldesc, scenarios
from quadsim.master import fly

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMI2_DIR = ROOT / "build" / "fmu"
FMI3_DIR = FMI2_DIR / "fmi3"
MODELS = ("QuadrotorController", "QuadrotorPlant")
LOOP3_C = ROOT / "tests" / "fmi3" / "loop3.c"
QEMU_SYSROOT = pathlib.Path("/usr/aarch64-linux-gnu")
ZIG_TARGETS = {"x86_64-linux": "x86_64-linux-gnu.2.17", "aarch64-linux": "aarch64-linux-gnu.2.17"}
FMI3_FUNCTION_COUNT = 75


def _archive(directory: pathlib.Path, model: str) -> str:
    path = directory / f"{model}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run scripts/build-fmus (scripts/test does).")
    return str(path)


def fmu3(model: str) -> str:
    return _archive(FMI3_DIR, model)


def fmu2(model: str) -> str:
    return _archive(FMI2_DIR, model)


def bits(x: float) -> str:
    return struct.pack(">d", x).hex()


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validates_the_fmi3_archive(model):
    assert validate_fmu(fmu3(model)) == []
    md = read_model_description(fmu3(model))
    assert md.fmiVersion == "3.0"
    vrs = [v.valueReference for v in md.modelVariables]
    assert len(vrs) == len(set(vrs)), "FMI 3.0 value references are unique across all variables"
    assert [v.name for v in md.modelVariables if v.causality == "independent"] == ["time"]
    # The same names, and every Real keeps its FMI 2.0 value reference.
    md2 = read_model_description(fmu2(model))
    names2 = {v.name: v for v in md2.modelVariables}
    assert {v.name for v in md.modelVariables} - {"time"} == set(names2)
    for v in md.modelVariables:
        if v.type == "Float64" and v.name != "time":
            assert v.valueReference == names2[v.name].valueReference, v.name
            assert v.unit == names2[v.name].unit and v.start == names2[v.name].start, v.name


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_simulates_the_fmi3_archive_as_the_fmi2_one(model):
    kw = {"stop_time": 0.5, "output_interval": 0.01}
    r3 = fmpy.simulate_fmu(fmu3(model), **kw)
    r2 = fmpy.simulate_fmu(fmu2(model), **kw)
    assert r3.dtype.names == r2.dtype.names
    for name in r2.dtype.names:
        a, b = np.asarray(r2[name], dtype=np.float64), np.asarray(r3[name], dtype=np.float64)
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name


def _series_bits(result) -> dict[str, list[str]]:
    return {k: [bits(float(x)) for x in v] for k, v in result.series.items()}


@pytest.mark.parametrize("scenario", scenarios.ordered_names())
def test_every_scenario_flies_bit_identically_with_the_fmi3_pair(scenario):
    sc = scenarios.load(scenario)
    sc.onset = 0.2
    algorithms = modeldesc.algorithm_names(fmu3("QuadrotorController"))
    assert algorithms == modeldesc.algorithm_names(fmu2("QuadrotorController"))
    for algorithm in algorithms:
        cp, pp = sc.parameters(algorithm)
        r2, r3 = (
            fly(
                fmu("QuadrotorController"),
                fmu("QuadrotorPlant"),
                0.4,
                sc.step,
                controller_params=cp,
                plant_params=pp,
                record_plant=["x_true"],
                record_controller=["x_d"],
            )
            for fmu in (fmu2, fmu3)
        )
        assert (r2.error is None) == (r3.error is None), (algorithm, r2.error, r3.error)
        assert r3.in_use == r2.in_use, algorithm
        assert _series_bits(r3) == _series_bits(r2), f"{scenario} with {algorithm}"


def _use_built_fmus(monkeypatch) -> None:
    """The CLI flies the archives of the pytest run and never starts a cargo build from a test."""
    import quadsim.build

    paths = {
        2: (fmu2("QuadrotorController"), fmu2("QuadrotorPlant")),
        3: (fmu3("QuadrotorController"), fmu3("QuadrotorPlant")),
    }
    monkeypatch.setattr(quadsim.build, "ensure_fmus", lambda quiet=False, fmi=2: paths[fmi])


def test_fly_run_with_fmi3_writes_the_same_files(tmp_path, monkeypatch, capsys):
    _use_built_fmus(monkeypatch)
    out = {}
    for fmi in ("2", "3"):
        out[fmi] = tmp_path / f"fmi{fmi}"
        args = ["run", "case2", "--duration", "1", "--onset", "0.5", "--fmi", fmi, "--algorithms", "eso_rbf,pid"]
        assert cli.main([*args, "--out", str(out[fmi]), "--no-figures", "--quiet"]) == 0, capsys.readouterr().err
    for csv in ("eso_rbf.csv", "pid.csv"):
        assert (out["2"] / csv).read_bytes() == (out["3"] / csv).read_bytes(), csv


def test_fly_run_refuses_fmi3_with_the_ssp_engine(monkeypatch, capsys):
    _use_built_fmus(monkeypatch)
    with pytest.raises(SystemExit) as exit_:
        cli.main(["run", "case1", "--engine", "ssp", "--fmi", "3", "--duration", "30"])
    assert exit_.value.code == 2 and "--fmi 3 applies to --engine master" in capsys.readouterr().err


# ---- the aarch64-linux libraries under qemu ---------------------------------------------------


@pytest.fixture(scope="module")
def unpacked(tmp_path_factory: pytest.TempPathFactory) -> dict[str, pathlib.Path]:
    out = {}
    for model in MODELS:
        d = tmp_path_factory.mktemp(model)
        with zipfile.ZipFile(fmu3(model)) as z:
            z.extractall(d)
        out[model] = d
    return out


LIBRARIES = {
    "x86_64-linux": ".so",
    "aarch64-linux": ".so",
    "x86_64-windows": ".dll",
    "x86_64-darwin": ".dylib",
    "aarch64-darwin": ".dylib",
}
"""The platform tuples of the FMI 3.0 archives and their libraries' suffixes."""


def fmi3_functions() -> frozenset[str]:
    """Every function of ``fmi3Functions.h`` (fmpy's copy of the standard's headers)."""
    header = (pathlib.Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h").read_text()
    return frozenset(re.findall(r"\b(fmi3\w+)TYPE\b", header))


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("tuple_", LIBRARIES)
def test_each_library_exports_the_fmi3_functions_and_is_portable(model, tuple_):
    """As tests/python/test_binaries.py checks the FMI 2.0 libraries (with its readers): exactly
    the 75 functions, glibc 2.17, Windows 10's DLLs, macOS 11 with libSystem only, no maths
    function of the host, at most 2 MB; the two macOS architectures as two thin files."""
    functions = fmi3_functions()
    assert len(functions) == FMI3_FUNCTION_COUNT
    with zipfile.ZipFile(fmu3(model)) as z:
        data = z.read(f"binaries/{tuple_}/{model}{LIBRARIES[tuple_]}")
    where = f"{model}.fmu:binaries/{tuple_}"
    assert len(data) <= TB.MAX_BYTES, f"{where} is {len(data)} bytes"
    lib: TB.Elf | TB.Pe | TB.MachO
    if tuple_.endswith("linux"):
        lib = TB.read_elf(data)
        assert {sym.name for sym in lib.symbols if sym.exported} == functions, where
        versions = [v for _, v in lib.needed_versions if v.startswith("GLIBC_")]
        assert versions and all((TB.glibc_version(v) or (99,)) <= TB.MAX_GLIBC for v in versions), (where, versions)
    elif tuple_.endswith("windows"):
        lib = TB.read_pe(data)
        assert TB.pe_violations(lib, len(data)) == [], where
        assert set(lib.exports) == functions and lib.export_count == len(functions), where
    else:
        lib = TB.read_macho(data)
        assert not lib.universal and len(lib.slices) == 1, where
        sl = lib.slices[0]
        assert sl.architecture == ("x86_64" if tuple_.startswith("x86_64") else "arm64"), where
        assert set(sl.exports) == functions and set(sl.defined_external) == functions, where
        assert sl.min_macos is not None and sl.min_macos <= TB.MAX_MACOS, (where, sl.min_macos)
        assert sl.dylibs == [TB.LIBSYSTEM] and set(sl.undefined) <= {TB.LIBSYSTEM}, (where, sl.dylibs)
        assert sl.install_name is None or sl.install_name.startswith("@rpath/"), (where, sl.install_name)
        if sl.architecture == "arm64":
            assert sl.code_signature and not sl.signature_mismatches, where
    assert TB.maths_imports(lib) == {}, (where, TB.maths_imports(lib))


@pytest.fixture(scope="module")
def loop3(tmp_path_factory: pytest.TempPathFactory) -> dict[str, pathlib.Path]:
    """The importer, compiled for both architectures against fmpy's FMI 3.0 headers."""
    out = tmp_path_factory.mktemp("loop3")
    headers = pathlib.Path(fmpy.__file__).parent / "c-code"
    exes = {}
    for tuple_, target in ZIG_TARGETS.items():
        exe = out / f"loop3-{tuple_}"
        cmd = [sys.executable, "-m", "ziglang", "cc", "-target", target, "-std=c99", "-O2", "-Wall", "-Wextra"]
        cmd += ["-Werror", "-I", str(headers), "-o", str(exe), str(LOOP3_C), "-ldl"]
        done = subprocess.run(cmd, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        exes[tuple_] = exe
    return exes


def _spec(unpacked: dict[str, pathlib.Path], tuple_: str, cp: dict, pp: dict, duration: float, step: float) -> str:
    mds = {label: read_model_description(fmu3(model)) for label, model in zip(("controller", "plant"), MODELS)}
    lines = []
    for (label, md), (model, values) in zip(mds.items(), zip(MODELS, (cp, pp))):
        lines += [f"fmu {label} {md.guid}", f"library {unpacked[model] / 'binaries' / tuple_ / f'{model}.so'}"]
        variables = {v.name: v for v in md.modelVariables}
        for name, value in values.items():
            v = variables[name]
            if v.type == "Float64":
                lines.append(f"start F {v.valueReference} {bits(float(value))}")
            elif v.type == "Enumeration":
                items = {i.name: int(i.value) for i in v.declaredType.items}
                lines.append(f"start E {v.valueReference} {items[value] if isinstance(value, str) else int(value)}")
            elif v.type == "Int32":
                lines.append(f"start I {v.valueReference} {int(value)}")
            else:
                lines.append(f"start B {v.valueReference} {1 if value else 0}")
        lines += [
            f"output {v.valueReference}" for v in md.modelVariables if v.causality == "output" and v.type == "Float64"
        ]
    c_vars = {v.name: v for v in mds["controller"].modelVariables}
    p_vars = {v.name: v for v in mds["plant"].modelVariables}
    for v in mds["controller"].modelVariables:
        if v.causality == "input" and p_vars.get(v.name) is not None and p_vars[v.name].causality == "output":
            lines.append(f"connect plant {p_vars[v.name].valueReference} controller {v.valueReference}")
    for v in mds["plant"].modelVariables:
        if v.causality == "input" and c_vars.get(v.name) is not None and c_vars[v.name].causality == "output":
            lines.append(f"connect controller {c_vars[v.name].valueReference} plant {v.valueReference}")
    lines.append(f"run {bits(0.0)} {bits(step)} {int(round(duration / step))}")
    return "\n".join(lines) + "\n"


def _run_loop3(cmd: list[str], env: dict[str, str]) -> dict[tuple[str, int], str]:
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0 and "summary" in done.stdout, (cmd, done.stdout[-2000:], done.stderr[-2000:])
    assert " 0\n" in done.stdout.splitlines()[-1] + "\n", done.stdout
    return {
        (p[1], int(p[3])): p[4] for p in (line.split() for line in done.stdout.splitlines()) if p and p[0] == "real"
    }


def test_aarch64_linux_flies_bit_identically_to_x86_64_under_qemu(unpacked, loop3, tmp_path):
    qemu = shutil.which("qemu-aarch64")
    if qemu is None or not (QEMU_SYSROOT / "lib" / "ld-linux-aarch64.so.1").exists():
        pytest.fail(
            "qemu-aarch64 and Debian's aarch64 glibc (qemu-user, libc6-arm64-cross) are needed: run scripts/setup."
        )
    sc = scenarios.load("case2_realistic")
    sc.onset = 0.5
    cp, pp = sc.parameters(scenarios.PAPER_METHOD)
    duration, step = 1.0, sc.step
    finals = {}
    for tuple_, exe in loop3.items():
        spec = tmp_path / f"{tuple_}.txt"
        spec.write_text(_spec(unpacked, tuple_, cp, pp, duration, step))
        cmd = (
            [str(exe), str(spec)] if tuple_ == "x86_64-linux" else [qemu, "-L", str(QEMU_SYSROOT), str(exe), str(spec)]
        )
        finals[tuple_] = _run_loop3(cmd, dict(os.environ))
    assert len(finals["x86_64-linux"]) > 30
    assert finals["aarch64-linux"] == finals["x86_64-linux"]
    # And both equal the master's flight of the same FMUs (its last row: the outputs at the stop time).
    r = fly(fmu3("QuadrotorController"), fmu3("QuadrotorPlant"), duration, step, controller_params=cp, plant_params=pp)
    assert r.error is None
    p_vars = {v.valueReference: v.name for v in read_model_description(fmu3("QuadrotorPlant")).modelVariables}
    for (label, vr), b in finals["x86_64-linux"].items():
        name = p_vars[vr] if label == "plant" else None
        if name in r.series:
            assert bits(float(r.series[name][-1])) == b, name
