"""The shared libraries inside the packaged FMUs are portable and small (issue 16).

Each `binaries/linux64/<id>.so` of build/fmu/*.fmu must
- need no glibc symbol version above 2.17 (the manylinux2014 baseline), so the FMU loads on
  RHEL/CentOS 7, Ubuntu 14.04 and everything newer;
- export (define, with default visibility) the 34 FMI 2.0 co-simulation functions and no other
  dynamic symbol;
- be at most 2 MB (2,000,000 bytes): no debug information, no symbol table.

The ELF file is read here with `struct` (the dynamic symbol table, the GNU symbol versions and the
version needs), so the test needs no binutils; where `objdump` exists, the reader is checked
against it.
"""

from __future__ import annotations

import ctypes.util
import os
import re
import shutil
import struct
import subprocess
import zipfile
from dataclasses import dataclass

import pytest

MAX_GLIBC = (2, 17)
MAX_BYTES = 2_000_000

# FMI 2.0 standard, section 2.1 (common functions) and 4.2 (co-simulation functions).
FMI2_CS_FUNCTIONS = frozenset(
    """
    fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
    fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate
    fmi2Reset fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger
    fmi2SetBoolean fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate
    fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
    fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
    fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
    fmi2GetBooleanStatus fmi2GetStringStatus
    """.split()
)
assert len(FMI2_CS_FUNCTIONS) == 34

SHT_DYNSYM = 11
SHT_GNU_VERNEED = 0x6FFFFFFE
SHT_GNU_VERSYM = 0x6FFFFFFF
STB_GLOBAL, STB_WEAK, STB_GNU_UNIQUE = 1, 2, 10
STV_HIDDEN, STV_INTERNAL = 2, 1


@dataclass(frozen=True)
class Symbol:
    name: str
    defined: bool  # st_shndx != SHN_UNDEF
    exported: bool  # defined, global/weak/unique binding, default or protected visibility
    version: str | None  # the version needed from another object (e.g. "GLIBC_2.14"), if any


@dataclass(frozen=True)
class Elf:
    symbols: list[Symbol]
    needed_versions: list[tuple[str, str]]  # (library, version name) of .gnu.version_r


def _cstr(blob: bytes, offset: int) -> str:
    end = blob.index(b"\0", offset)
    return blob[offset:end].decode()


def read_elf(data: bytes) -> Elf:
    """The dynamic symbols and version needs of a 64-bit little-endian ELF shared library."""
    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:
        raise ValueError("not a 64-bit little-endian ELF file")
    (shoff,) = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", data, 0x3A)
    if shoff == 0 or shnum == 0:
        raise ValueError("the ELF file has no section headers")
    sections = [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize) for i in range(shnum)]

    def body(sec: tuple[int, ...]) -> bytes:
        return data[sec[4] : sec[4] + sec[5]]

    by_type = {s[1]: s for s in sections}
    dynsym = by_type.get(SHT_DYNSYM)
    if dynsym is None:
        raise ValueError("the ELF file has no dynamic symbol table")
    dynstr = body(sections[dynsym[6]])

    needed: list[tuple[str, str]] = []
    version_of_index: dict[int, str] = {}
    verneed = by_type.get(SHT_GNU_VERNEED)
    if verneed is not None:
        blob, strings = body(verneed), body(sections[verneed[6]])
        off = 0
        for _ in range(verneed[7]):  # sh_info: the number of Verneed entries
            _, cnt, file, aux, nxt = struct.unpack_from("<HHIII", blob, off)
            aoff = off + aux
            for _ in range(cnt):
                _, _, other, name, anext = struct.unpack_from("<IHHII", blob, aoff)
                version_of_index[other] = _cstr(strings, name)
                needed.append((_cstr(strings, file), _cstr(strings, name)))
                aoff += anext
            if nxt == 0:
                break
            off += nxt

    versym = by_type.get(SHT_GNU_VERSYM)
    versions = body(versym) if versym is not None else b""
    symbols = []
    for i in range(dynsym[5] // 24):
        name, info, other, shndx, _, _ = struct.unpack_from("<IBBHQQ", data, dynsym[4] + i * 24)
        if i == 0:
            continue  # the null symbol
        bind, visibility = info >> 4, other & 3
        defined = shndx != 0
        exported = (
            defined and bind in (STB_GLOBAL, STB_WEAK, STB_GNU_UNIQUE) and visibility not in (STV_HIDDEN, STV_INTERNAL)
        )
        index = struct.unpack_from("<H", versions, 2 * i)[0] & 0x7FFF if versions else 0
        symbols.append(Symbol(_cstr(dynstr, name), defined, exported, version_of_index.get(index)))
    return Elf(symbols, needed)


def glibc_version(name: str) -> tuple[int, ...] | None:
    """(2, 17) for "GLIBC_2.17"; None for a version that is not a numbered glibc one."""
    m = re.fullmatch(r"GLIBC_(\d+(?:\.\d+)*)", name)
    return tuple(int(p) for p in m.group(1).split(".")) if m else None


def violations(elf: Elf, size: int) -> list[str]:
    """Everything that makes a library non-portable or too large, one sentence each."""
    out = []
    for lib, ver in elf.needed_versions:
        if ver.startswith("GLIBC_"):
            v = glibc_version(ver)
            if v is None or v > MAX_GLIBC:
                users = sorted(s.name for s in elf.symbols if s.version == ver)
                out.append(
                    f"needs {ver} from {lib} (glibc 2.17 has no such version) for {', '.join(users) or 'no symbol'}"
                )
    foreign = sorted(s.name for s in elf.symbols if s.exported and not s.name.startswith("fmi2"))
    if foreign:
        out.append(f"exports {len(foreign)} symbols that are not fmi2 functions: {', '.join(foreign[:20])}")
    if size > MAX_BYTES:
        out.append(f"is {size} bytes, more than {MAX_BYTES}")
    return out


def packaged_library(fmu: str) -> tuple[str, bytes]:
    with zipfile.ZipFile(fmu) as z:
        libs = [n for n in z.namelist() if n.startswith("binaries/linux64/") and n.endswith(".so")]
        assert len(libs) == 1, f"{fmu} should hold exactly one binaries/linux64/*.so, holds {libs}"
        return libs[0], z.read(libs[0])


@pytest.fixture(params=["controller_fmu", "plant_fmu"])
def library(request):
    fmu = request.getfixturevalue(request.param)
    name, data = packaged_library(fmu)
    return f"{fmu}:{name}", data


def test_packaged_library_is_portable_stripped_and_small(library):
    where, data = library
    problems = violations(read_elf(data), len(data))
    assert not problems, f"{where} " + "; ".join(problems)


def test_packaged_library_exports_exactly_the_fmi2_functions(library):
    where, data = library
    exported = {s.name for s in read_elf(data).symbols if s.exported}
    assert exported == FMI2_CS_FUNCTIONS, (
        f"{where}: missing {sorted(FMI2_CS_FUNCTIONS - exported)}, extra {sorted(exported - FMI2_CS_FUNCTIONS)}"
    )


def test_packaged_library_links_against_glibc(library):
    # The glibc check above is only meaningful if the library does use versioned glibc symbols.
    where, data = library
    elf = read_elf(data)
    glibc = [v for lib, v in elf.needed_versions if lib.startswith("libc.so") and glibc_version(v)]
    assert glibc, f"{where} needs no versioned symbol from libc.so.6: {elf.needed_versions}"


@pytest.mark.skipif(shutil.which("objdump") is None, reason="binutils' objdump is not installed")
def test_the_elf_reader_agrees_with_objdump(library, tmp_path):
    where, data = library
    path = tmp_path / "lib.so"
    path.write_bytes(data)
    text = subprocess.run(["objdump", "-T", str(path)], check=True, capture_output=True, text=True).stdout
    rows = [line.split() for line in text.splitlines() if re.match(r"^[0-9a-f]{16} ", line)]
    # objdump -T: value, flags..., section, size, [version], name; undefined ones have *UND*.
    theirs_defined = {r[-1] for r in rows if "*UND*" not in r}
    theirs_versions = {r[-2].strip("()") for r in rows if "*UND*" in r and r[-2].startswith("(")}
    elf = read_elf(data)
    assert {s.name for s in elf.symbols if s.defined} == theirs_defined, where
    assert {s.version for s in elf.symbols if s.version and not s.defined} == theirs_versions, where


def test_the_checks_flag_a_library_that_breaks_them():
    def sym(name, version=None, exported=False):
        return Symbol(name, exported, exported, version)

    good = Elf([sym("memcpy", "GLIBC_2.14"), sym("fmi2DoStep", exported=True)], [("libc.so.6", "GLIBC_2.14")])
    assert violations(good, 800_000) == []
    bad = Elf(
        [
            sym("pthread_key_create", "GLIBC_2.34"),
            sym("fmi2DoStep", exported=True),
            sym("rust_eh_personality", exported=True),
        ],
        [("libc.so.6", "GLIBC_2.34"), ("libc.so.6", "GLIBC_2.2.5")],
    )
    problems = violations(bad, 8_000_000)
    assert problems == [
        "needs GLIBC_2.34 from libc.so.6 (glibc 2.17 has no such version) for pthread_key_create",
        "exports 1 symbols that are not fmi2 functions: rust_eh_personality",
        "is 8000000 bytes, more than 2000000",
    ]
    assert glibc_version("GLIBC_2.17") == (2, 17) and glibc_version("GLIBC_2.2.5") == (2, 2, 5)
    assert glibc_version("GLIBC_2.18") > MAX_GLIBC >= glibc_version("GLIBC_2.3.4")  # type: ignore[operator]
    assert violations(Elf([], [("libc.so.6", "GLIBC_PRIVATE")]), 1) == [
        "needs GLIBC_PRIVATE from libc.so.6 (glibc 2.17 has no such version) for no symbol"
    ]


def test_the_reader_sees_a_host_library_that_breaks_them():
    # The system's libm, built against this machine's glibc: it exports sin, cos, ... (none an
    # fmi2 function), so the reader and the checks must flag it.
    name = ctypes.util.find_library("m")
    candidates = [
        p
        for p in (f"/lib/x86_64-linux-gnu/{name}", f"/usr/lib/x86_64-linux-gnu/{name}", f"/lib64/{name}")
        if name and os.path.exists(p)
    ]
    if not candidates:
        pytest.skip(f"no system libm found (find_library gave {name!r})")
    data = open(candidates[0], "rb").read()
    elf = read_elf(data)
    assert any(s.exported and s.name == "sin" for s in elf.symbols), candidates[0]
    assert any(p.startswith("exports ") for p in violations(elf, len(data))), candidates[0]
