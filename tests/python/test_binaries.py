"""The shared libraries inside the packaged FMUs are portable and small.

Every FMU of build/fmu/*.fmu holds one library per platform, and each
- exports (defines, visibly) the 34 FMI 2.0 co-simulation functions and no other symbol;
- imports no maths function (sin, exp, pow, ...) from the machine it runs on, so that an FMU gives
  the same numbers on every platform and every version of the host's C library;
- is at most 2 MB (2,000,000 bytes): no debug information, no symbol table.
Besides,
- `binaries/linux64/<id>.so` (ELF) needs no glibc symbol version above 2.17 (the manylinux2014
  baseline), so the FMU loads on RHEL/CentOS 7, Ubuntu 14.04 and everything newer;
- `binaries/win64/<id>.dll` (PE) is an x86_64 DLL that imports only from DLLs that Windows 10
  ships (kernel32, ntdll, the Universal CRT, ...);
- `binaries/darwin64/<id>.dylib` (Mach-O) is one universal file with an x86_64 and an arm64 slice,
  each for macOS 11 or older, loading only libSystem and taking every undefined symbol from it
  (two-level namespace), the arm64 slice code-signed, its install name not a build path.

The files are read here with `struct` (ELF: the dynamic symbol table, the GNU symbol versions and
the version needs; PE: the export and import tables; Mach-O: the universal header, the load
commands, the symbol table and dyld's export trie), so the test needs no binutils; where `objdump`
or `llvm-nm` exists, the readers are checked against it.
"""

from __future__ import annotations

import ctypes.util
import hashlib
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
    library: str | None = None  # the object that version is needed from (e.g. "libm.so.6"), if any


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
    library_of_index: dict[int, str] = {}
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
                library_of_index[other] = _cstr(strings, file)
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
        symbols.append(
            Symbol(_cstr(dynstr, name), defined, exported, version_of_index.get(index), library_of_index.get(index))
        )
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


# --- PE (Windows) ---------------------------------------------------------------------------------

IMAGE_FILE_MACHINE_AMD64 = 0x8664
IMAGE_FILE_DLL = 0x2000
PE32_PLUS = 0x20B
DIR_EXPORT, DIR_IMPORT, DIR_DELAY_IMPORT = 0, 1, 13

# The DLLs a library may import from: every one is part of Windows 10 (the Universal CRT is an
# operating-system component since Windows 10; api-ms-win-* are API sets the system resolves).
WINDOWS10_DLLS = frozenset(
    """
    kernel32.dll ntdll.dll bcryptprimitives.dll bcrypt.dll advapi32.dll userenv.dll ws2_32.dll
    msvcrt.dll ucrtbase.dll api-ms-win-core-synch-l1-2-0.dll
    api-ms-win-crt-runtime-l1-1-0.dll api-ms-win-crt-stdio-l1-1-0.dll api-ms-win-crt-heap-l1-1-0.dll
    api-ms-win-crt-math-l1-1-0.dll api-ms-win-crt-string-l1-1-0.dll api-ms-win-crt-convert-l1-1-0.dll
    api-ms-win-crt-environment-l1-1-0.dll api-ms-win-crt-filesystem-l1-1-0.dll
    api-ms-win-crt-locale-l1-1-0.dll api-ms-win-crt-time-l1-1-0.dll api-ms-win-crt-utility-l1-1-0.dll
    api-ms-win-crt-private-l1-1-0.dll api-ms-win-crt-process-l1-1-0.dll
    """.split()
)


@dataclass(frozen=True)
class Pe:
    machine: int
    characteristics: int
    exports: list[str]  # the names of the export table
    export_count: int  # entries of its address table: named ones and those exported by ordinal only
    imports: dict[str, list[str]]  # DLL name -> imported functions ("#<n>" for one imported by ordinal)


def read_pe(data: bytes) -> Pe:
    """The export and import tables (delay-loaded imports included) of a PE32+ DLL."""
    if data[:2] != b"MZ":
        raise ValueError("not a PE file (no MZ header)")
    (pe,) = struct.unpack_from("<I", data, 0x3C)
    if data[pe : pe + 4] != b"PE\0\0":
        raise ValueError("not a PE file (no PE signature)")
    machine, nsections, _, _, _, optsize, characteristics = struct.unpack_from("<HHIIIHH", data, pe + 4)
    opt = pe + 24
    (magic,) = struct.unpack_from("<H", data, opt)
    if magic != PE32_PLUS:
        raise ValueError(f"not a PE32+ (64-bit) image: optional header magic {magic:#x}")
    (ndirs,) = struct.unpack_from("<I", data, opt + 108)
    dirs = [struct.unpack_from("<II", data, opt + 112 + 8 * i) for i in range(ndirs)]
    sections = [struct.unpack_from("<8sIIII", data, opt + optsize + 40 * i) for i in range(nsections)]

    def offset(rva: int) -> int:
        for _, vsize, vaddr, rawsize, rawptr in sections:
            if vaddr <= rva < vaddr + max(vsize, rawsize):
                return rawptr + rva - vaddr
        raise ValueError(f"RVA {rva:#x} lies in no section")

    def cstr(rva: int) -> str:
        return _cstr(data, offset(rva))

    def names(thunks_rva: int) -> list[str]:
        out: list[str] = []
        at = offset(thunks_rva)
        while True:
            (thunk,) = struct.unpack_from("<Q", data, at)
            if thunk == 0:
                return out
            out.append(f"#{thunk & 0xFFFF}" if thunk >> 63 else _cstr(data, offset(thunk & 0x7FFFFFFF) + 2))
            at += 8

    exports: list[str] = []
    count = 0
    if ndirs > DIR_EXPORT and dirs[DIR_EXPORT][0]:
        ed = offset(dirs[DIR_EXPORT][0])
        _, _, _, _, _, _, count, nnames, _, names_rva, _ = struct.unpack_from("<IIHHIIIIIII", data, ed)
        exports = [cstr(struct.unpack_from("<I", data, offset(names_rva) + 4 * i)[0]) for i in range(nnames)]
    imports: dict[str, list[str]] = {}
    if ndirs > DIR_IMPORT and dirs[DIR_IMPORT][0]:
        at = offset(dirs[DIR_IMPORT][0])
        while True:
            lookup, _, _, name, first = struct.unpack_from("<IIIII", data, at)
            if name == 0:
                break
            imports.setdefault(cstr(name), []).extend(names(lookup or first))
            at += 20
    if ndirs > DIR_DELAY_IMPORT and dirs[DIR_DELAY_IMPORT][0]:
        at = offset(dirs[DIR_DELAY_IMPORT][0])
        while True:
            _, name, _, _, name_table = struct.unpack_from("<IIIII", data, at)
            if name == 0:
                break
            imports.setdefault(cstr(name), []).extend(names(name_table))
            at += 32
    return Pe(machine, characteristics, exports, count, imports)


def pe_violations(pe: Pe, size: int) -> list[str]:
    """Everything that keeps a Windows DLL from loading on any Windows 10 or that is too large."""
    out = []
    if pe.machine != IMAGE_FILE_MACHINE_AMD64:
        out.append(f"is for machine {pe.machine:#x}, not x86_64 ({IMAGE_FILE_MACHINE_AMD64:#x})")
    if not pe.characteristics & IMAGE_FILE_DLL:
        out.append("is not marked as a DLL")
    foreign = sorted(d for d in pe.imports if d.lower() not in WINDOWS10_DLLS)
    for dll in foreign:
        out.append(f"imports {', '.join(pe.imports[dll])} from {dll}, which is not a DLL of Windows 10")
    if pe.export_count != len(pe.exports):
        out.append(f"exports {pe.export_count - len(pe.exports)} functions by ordinal only")
    if size > MAX_BYTES:
        out.append(f"is {size} bytes, more than {MAX_BYTES}")
    return out


# --- Mach-O (macOS) -------------------------------------------------------------------------------

FAT_MAGIC = 0xCAFEBABE
MH_MAGIC_64 = 0xFEEDFACF
MH_TWOLEVEL = 0x80
CPU_TYPES = {0x01000007: "x86_64", 0x0100000C: "arm64"}
LC_SYMTAB, LC_ID_DYLIB = 0x2, 0xD
# Every load command that adds a library whose symbols can be bound (their order gives the ordinals).
LC_DYLIBS = {0xC: "load", 0x80000018: "weak", 0x8000001F: "reexport", 0x20: "lazy", 0x80000023: "upward"}
LC_VERSION_MIN_MACOSX, LC_BUILD_VERSION = 0x24, 0x32
LC_DYLD_INFO, LC_DYLD_INFO_ONLY, LC_DYLD_EXPORTS_TRIE = 0x22, 0x80000022, 0x80000033
LC_CODE_SIGNATURE = 0x1D
PLATFORM_MACOS = 1
N_STAB, N_PEXT, N_TYPE, N_EXT, N_SECT = 0xE0, 0x10, 0x0E, 0x01, 0x0E
SELF_LIBRARY_ORDINAL, DYNAMIC_LOOKUP_ORDINAL, EXECUTABLE_ORDINAL = 0, 0xFF, 0xFE
LIBSYSTEM = "/usr/lib/libSystem.B.dylib"
MACOS_ARCHITECTURES = frozenset({"x86_64", "arm64"})
MAX_MACOS = (11, 0, 0)


def c_name(symbol: str) -> str:
    """The C name of a Mach-O symbol: without the one leading underscore the compiler added."""
    return symbol[1:] if symbol.startswith("_") else symbol


@dataclass(frozen=True)
class MachOSlice:
    architecture: str  # from the slice's own header: "x86_64", "arm64" or "cpu <n>"
    flags: int
    install_name: str | None
    dylibs: list[str]  # install names of the libraries it loads, in ordinal order
    exports: list[str]  # C names in the export trie, which is what dyld looks up
    defined_external: list[str]  # C names of the symbol table's external definitions
    undefined: dict[str, list[str]]  # library -> C names bound to it ("flat lookup" for no library)
    min_macos: tuple[int, int, int] | None
    code_signature: bool
    signature_mismatches: int  # pages whose hash in the signature's code directory is not theirs


@dataclass(frozen=True)
class MachO:
    universal: bool
    fat_architectures: list[str]  # what the universal header says each slice is
    slices: list[MachOSlice]


def _uleb(blob: bytes, at: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        b = blob[at]
        at += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if b < 0x80:
            return value, at


def _export_trie(blob: bytes) -> list[str]:
    """The names of dyld's export trie (mach-o/loader.h: terminal info, then labelled edges)."""
    out = []
    todo = [(0, "")] if blob else []
    while todo:
        node, prefix = todo.pop()
        size, at = _uleb(blob, node)
        if size:
            out.append(prefix)
        at += size
        children = blob[at]
        at += 1
        for _ in range(children):
            end = blob.index(b"\0", at)
            label = blob[at:end].decode()
            child, at = _uleb(blob, end + 1)
            todo.append((child, prefix + label))
    return sorted(out)


CSMAGIC_CODEDIRECTORY = 0xFADE0C02
CS_HASHTYPE_SHA256 = 2


def _signature_mismatches(data: bytes, offset: int, size: int) -> int:
    """How many pages of the file do not hash to what the code signature's code directory says
    (the check macOS makes before it runs a page of arm64 code)."""
    blob = data[offset : offset + size]
    _, _, count = struct.unpack_from(">III", blob, 0)
    bad = 0
    for i in range(count):
        _, at = struct.unpack_from(">II", blob, 12 + 8 * i)
        if struct.unpack_from(">I", blob, at)[0] != CSMAGIC_CODEDIRECTORY:
            continue
        cd = blob[at:]
        hash_offset, _, _, ncode, code_limit, hash_size, hash_type, _, page_log2 = struct.unpack_from(
            ">IIIIIBBBB", cd, 16
        )
        if hash_type != CS_HASHTYPE_SHA256:
            return ncode
        page = 1 << page_log2
        for k in range(ncode):
            want = cd[hash_offset + k * hash_size : hash_offset + (k + 1) * hash_size]
            bad += hashlib.sha256(data[k * page : min((k + 1) * page, code_limit)]).digest()[:hash_size] != want
    return bad


def _version(v: int) -> tuple[int, int, int]:
    return (v >> 16, (v >> 8) & 0xFF, v & 0xFF)


def read_macho_slice(data: bytes) -> MachOSlice:
    magic, cputype, _, _, ncmds, _, flags, _ = struct.unpack_from("<IiiIIIII", data, 0)
    if magic != MH_MAGIC_64:
        raise ValueError(f"not a 64-bit little-endian Mach-O file (magic {magic:#x})")
    install_name, dylibs, min_macos, signed, mismatches = None, [], None, False, 0
    symtab = trie = None
    at = 32
    for _ in range(ncmds):
        cmd, cmdsize = struct.unpack_from("<II", data, at)
        if cmd == LC_SYMTAB:
            symtab = struct.unpack_from("<IIII", data, at + 8)
        elif cmd in LC_DYLIBS or cmd == LC_ID_DYLIB:
            (name,) = struct.unpack_from("<I", data, at + 8)
            text = _cstr(data[: at + cmdsize], at + name)
            if cmd == LC_ID_DYLIB:
                install_name = text
            else:
                dylibs.append(text)
        elif cmd == LC_BUILD_VERSION:
            platform, minos = struct.unpack_from("<II", data, at + 8)
            if platform == PLATFORM_MACOS:
                min_macos = _version(minos)
        elif cmd == LC_VERSION_MIN_MACOSX:
            min_macos = _version(struct.unpack_from("<I", data, at + 8)[0])
        elif cmd in (LC_DYLD_INFO, LC_DYLD_INFO_ONLY):
            trie = struct.unpack_from("<II", data, at + 40)
        elif cmd == LC_DYLD_EXPORTS_TRIE:
            trie = struct.unpack_from("<II", data, at + 8)
        elif cmd == LC_CODE_SIGNATURE:
            signed = True
            mismatches = _signature_mismatches(data, *struct.unpack_from("<II", data, at + 8))
        at += cmdsize
    if symtab is None:
        raise ValueError("the Mach-O file has no symbol table")
    symoff, nsyms, stroff, strsize = symtab
    strings = data[stroff : stroff + strsize]
    defined_external: list[str] = []
    undefined: dict[str, list[str]] = {}
    for i in range(nsyms):
        strx, ntype, _, desc, _ = struct.unpack_from("<IBBHQ", data, symoff + 16 * i)
        if ntype & N_STAB or not ntype & N_EXT:
            continue
        name = c_name(_cstr(strings, strx))
        if ntype & N_TYPE == N_SECT and not ntype & N_PEXT:
            defined_external.append(name)
        elif ntype & N_TYPE == 0:  # N_UNDF
            ordinal = desc >> 8
            if ordinal == DYNAMIC_LOOKUP_ORDINAL or not flags & MH_TWOLEVEL:
                library = "flat lookup"
            elif ordinal in (SELF_LIBRARY_ORDINAL, EXECUTABLE_ORDINAL):
                library = "itself" if ordinal == SELF_LIBRARY_ORDINAL else "the executable"
            else:
                library = dylibs[ordinal - 1]
            undefined.setdefault(library, []).append(name)
    exports = [c_name(n) for n in _export_trie(data[trie[0] : trie[0] + trie[1]])] if trie else []
    arch = CPU_TYPES.get(cputype, f"cpu {cputype:#x}")
    return MachOSlice(
        arch, flags, install_name, dylibs, exports, sorted(defined_external), undefined, min_macos, signed, mismatches
    )


def read_macho(data: bytes) -> MachO:
    """A universal file's header and each slice, or a single-architecture file as one slice."""
    (magic,) = struct.unpack_from(">I", data, 0)
    if magic != FAT_MAGIC:
        return MachO(False, [], [read_macho_slice(data)])
    (n,) = struct.unpack_from(">I", data, 4)
    fat, slices = [], []
    for i in range(n):
        cputype, _, off, size, _ = struct.unpack_from(">iiIII", data, 8 + 20 * i)
        fat.append(CPU_TYPES.get(cputype, f"cpu {cputype:#x}"))
        slices.append(read_macho_slice(data[off : off + size]))
    return MachO(True, fat, slices)


def macho_violations(m: MachO, size: int) -> list[str]:
    """Everything that keeps the macOS library from loading on macOS 11 or later, on Intel and Apple
    silicon, or that is too large."""
    out = []
    if not m.universal:
        out.append("is not a universal file")
    if sorted(m.fat_architectures) != sorted(MACOS_ARCHITECTURES):
        out.append(f"holds {', '.join(m.fat_architectures) or 'one architecture'}, not x86_64 and arm64")
    for fat_arch, s in zip(m.fat_architectures or [s.architecture for s in m.slices], m.slices):
        if s.architecture != fat_arch:
            out.append(f"has a slice declared {fat_arch} that is {s.architecture}")
        where = f"its {s.architecture} slice"
        if s.min_macos is None or s.min_macos > MAX_MACOS:
            shown = ".".join(map(str, s.min_macos)) if s.min_macos else "not stated"
            out.append(f"{where} needs macOS {shown}, but must load on macOS 11.0")
        if s.dylibs != [LIBSYSTEM]:
            out.append(f"{where} loads {', '.join(s.dylibs) or 'no library'}, not only {LIBSYSTEM}")
        for library, names in sorted(s.undefined.items()):
            if library != LIBSYSTEM:
                out.append(f"{where} takes {', '.join(sorted(names))} from {library}, not from {LIBSYSTEM}")
        if s.architecture == "arm64" and not s.code_signature:
            out.append(f"{where} has no code signature, without which macOS on arm64 does not load it")
        if s.signature_mismatches:
            out.append(
                f"{where} has a code signature that does not match {s.signature_mismatches} of its pages, "
                "so macOS does not load it"
            )
        if s.install_name is not None and not s.install_name.startswith("@rpath/"):
            out.append(f"{where} has the install name {s.install_name}, a path of the machine that built it")
    if size > MAX_BYTES:
        out.append(f"is {size} bytes, more than {MAX_BYTES}")
    return out


# --- The packaged libraries ------------------------------------------------------------------------

PLATFORMS = {"linux64": ".so", "win64": ".dll", "darwin64": ".dylib"}

# The C library's maths functions (C99/C11 <math.h>, the C23 additions, the common extensions of
# glibc, the BSDs and Windows' CRT), each also with its float (f) and long double (l) variant, and
# what compilers call in their place (Apple's __sincos_stret, __exp10, ...; glibc's __*_finite).
# A library that imports one of these computes with the host's libm, whose last-bit results differ
# between C libraries, versions and CPUs: the same FMU would then fly differently on another machine.
_MATHS_BASE = """
    acos asin atan atan2 cos sin tan sincos acosh asinh atanh cosh sinh tanh
    exp exp2 exp10 expm1 exp2m1 exp10m1 pow10 log log2 log10 log1p logp1 log2p1 log10p1 logb ilogb llogb
    frexp ldexp scalbn scalbln scalb significand modf pow pown powr rootn compoundn cbrt sqrt rsqrt hypot
    fabs erf erfc lgamma lgamma_r tgamma gamma gamma_r j0 j1 jn y0 y1 yn
    floor ceil round roundeven trunc rint nearbyint lrint llrint lround llround fromfp ufromfp fromfpx ufromfpx
    fmod remainder remquo drem copysign nan nextafter nexttoward nextup nextdown fdim fmax fmin fmaximum
    fminimum fmaximum_num fminimum_num fmaximum_mag fminimum_mag fma finite isinf isnan
    sinpi cospi tanpi asinpi acospi atanpi atan2pi
""".split()
MATHS_FUNCTIONS = frozenset(
    {v for f in _MATHS_BASE for v in (f, f + "f", f + "l")}
    | {f"__{f}_finite" for f in _MATHS_BASE}
    | {f"__{f}f_finite" for f in _MATHS_BASE}
    | set(
        """
        __sincos_stret __sincosf_stret __sincospi_stret __sincospif_stret __exp10 __exp10f
        __sinpi __sinpif __cospi __cospif __tanpi __tanpif
        _hypot _hypotf _copysign _copysignf _chgsign _chgsignf _logb _logbf _nextafter _nextafterf
        _scalb _scalbf _finite _finitef _isnan _isnanf _fpclass _fpclassf _j0 _j1 _jn _y0 _y1 _yn
        _CIsin _CIcos _CItan _CIasin _CIacos _CIatan _CIatan2 _CIsinh _CIcosh _CItanh _CIexp _CIlog
        _CIlog10 _CIpow _CIsqrt _CIfmod
        """.split()
    )
)


def packaged_library(fmu: str, platform: str) -> tuple[str, bytes]:
    folder = f"binaries/{platform}/"
    with zipfile.ZipFile(fmu) as z:
        libs = [n for n in z.namelist() if n.startswith(folder) and n.endswith(PLATFORMS[platform])]
        assert len(libs) == 1, f"{fmu} should hold exactly one {folder}*{PLATFORMS[platform]}, holds {libs}"
        return libs[0], z.read(libs[0])


def _library(request, platform: str) -> tuple[str, bytes]:
    fmu = request.getfixturevalue(request.param)
    name, data = packaged_library(fmu, platform)
    return f"{fmu}:{name}", data


@pytest.fixture(params=["controller_fmu", "plant_fmu"])
def library(request):
    """The Linux library (ELF) of each FMU."""
    return _library(request, "linux64")


@pytest.fixture(params=["controller_fmu", "plant_fmu"])
def windows_library(request):
    return _library(request, "win64")


@pytest.fixture(params=["controller_fmu", "plant_fmu"])
def macos_library(request):
    return _library(request, "darwin64")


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


def test_windows_library_loads_on_windows_10_and_is_small(windows_library):
    where, data = windows_library
    pe = read_pe(data)
    problems = pe_violations(pe, len(data))
    assert not problems, f"{where} " + "; ".join(problems)
    # The check is only meaningful if the import table was read: Rust's std needs kernel32.
    assert "kernel32.dll" in {d.lower() for d in pe.imports}, f"{where} imports {sorted(pe.imports)}"


def test_windows_library_exports_exactly_the_fmi2_functions(windows_library):
    where, data = windows_library
    pe = read_pe(data)
    exported = set(pe.exports)
    assert exported == FMI2_CS_FUNCTIONS and pe.export_count == len(FMI2_CS_FUNCTIONS), (
        f"{where}: {pe.export_count} exports; missing {sorted(FMI2_CS_FUNCTIONS - exported)}, "
        f"extra {sorted(exported - FMI2_CS_FUNCTIONS)}"
    )


def test_macos_library_is_universal_for_macos_11_and_small(macos_library):
    where, data = macos_library
    m = read_macho(data)
    problems = macho_violations(m, len(data))
    assert not problems, f"{where} " + "; ".join(problems)
    # The checks are only meaningful if the symbol table was read: every slice needs malloc.
    for s in m.slices:
        assert "malloc" in s.undefined.get(LIBSYSTEM, []), f"{where}: {s.architecture} {s.undefined}"


def test_macos_library_exports_exactly_the_fmi2_functions(macos_library):
    where, data = macos_library
    for s in read_macho(data).slices:
        for what, names in (("export trie", s.exports), ("symbol table", s.defined_external)):
            exported = set(names)
            assert exported == FMI2_CS_FUNCTIONS, (
                f"{where} ({s.architecture}, {what}): missing {sorted(FMI2_CS_FUNCTIONS - exported)}, "
                f"extra {sorted(exported - FMI2_CS_FUNCTIONS)}"
            )


def read_library(platform: str, data: bytes) -> Elf | Pe | MachO:
    if platform == "linux64":
        return read_elf(data)
    return read_pe(data) if platform == "win64" else read_macho(data)


def maths_imports(lib: Elf | Pe | MachO) -> dict[str, set[str]]:
    """The maths functions a library takes from elsewhere: {where from: names}."""
    found: dict[str, set[str]] = {}
    if isinstance(lib, Elf):
        for sym in lib.symbols:
            if not sym.defined and sym.name in MATHS_FUNCTIONS:
                found.setdefault(sym.library or "an unversioned library", set()).add(sym.name)
    elif isinstance(lib, Pe):
        for dll, names in lib.imports.items():
            if hits := set(names) & MATHS_FUNCTIONS:
                found.setdefault(dll, set()).update(hits)
    else:
        for s in lib.slices:
            for library, names in s.undefined.items():
                if hits := set(names) & MATHS_FUNCTIONS:
                    found.setdefault(f"{library} ({s.architecture} slice)", set()).update(hits)
    return found


def test_no_library_imports_maths_functions_from_the_host(controller_fmu, plant_fmu):
    # The models compute their maths in the library itself (pure Rust), so every platform's build
    # of an FMU gives the same numbers.
    offenders = []
    for fmu in (controller_fmu, plant_fmu):
        for platform in PLATFORMS:
            name, data = packaged_library(fmu, platform)
            for source, names in sorted(maths_imports(read_library(platform, data)).items()):
                offenders.append(f"{fmu}:{name} imports {', '.join(sorted(names))} from {source}")
    assert not offenders, "maths functions imported from the host:\n  " + "\n  ".join(offenders)


def test_every_library_is_at_most_2_mb(controller_fmu, plant_fmu):
    sizes = {
        f"{fmu}:{name}": len(data)
        for fmu in (controller_fmu, plant_fmu)
        for name, data in (packaged_library(fmu, p) for p in PLATFORMS)
    }
    assert all(n <= MAX_BYTES for n in sizes.values()), sizes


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


def _objdump_pe(path) -> tuple[set[str], dict[str, set[str]]] | None:
    """(exports, {DLL: imports}) as objdump -p prints them, or None if it cannot read PE files."""
    run = subprocess.run(["objdump", "-p", str(path)], capture_output=True, text=True)
    if run.returncode != 0:
        return None
    exports: set[str] = set()
    imports: dict[str, set[str]] = {}
    dll = section = None
    for line in run.stdout.splitlines():
        if line.startswith("The Import Tables"):
            section = "imports"
        elif line.startswith("The Export Tables"):
            section = "exports"
        elif section == "imports" and (m := re.match(r"\s+DLL Name: (\S+)", line)):
            dll = m.group(1)
            imports[dll] = set()
        elif section == "imports" and dll and (m := re.match(r"\s+[0-9a-f]+\s+\d+\s+(\S+)$", line)):
            imports[dll].add(m.group(1))
        elif section == "exports" and (m := re.match(r"\s+\[\s*\d+\] (\S+)$", line)):
            exports.add(m.group(1))
    return exports, imports


@pytest.mark.skipif(shutil.which("objdump") is None, reason="binutils' objdump is not installed")
def test_the_pe_reader_agrees_with_objdump(windows_library, tmp_path):
    where, data = windows_library
    path = tmp_path / "lib.dll"
    path.write_bytes(data)
    theirs = _objdump_pe(path)
    if theirs is None:
        pytest.skip("this objdump does not read PE files")
    pe = read_pe(data)
    assert set(pe.exports) == theirs[0], where
    assert {d: set(n) for d, n in pe.imports.items()} == theirs[1], where


@pytest.mark.skipif(shutil.which("llvm-nm") is None, reason="LLVM's llvm-nm is not installed")
def test_the_macho_reader_agrees_with_llvm_nm(macos_library, tmp_path):
    where, data = macos_library
    path = tmp_path / "lib.dylib"
    path.write_bytes(data)
    m = read_macho(data)
    for s in m.slices:
        arch = s.architecture
        text = subprocess.run(
            ["llvm-nm", "-m", "--arch", arch, str(path)], check=True, capture_output=True, text=True
        ).stdout
        undefined: dict[str, set[str]] = {}
        defined = set()
        for line in text.splitlines():
            if mm := re.match(r"\s+\(undefined\) external (\S+) \(from (\S+)\)$", line):
                undefined.setdefault(mm.group(2), set()).add(c_name(mm.group(1)))
            elif mm := re.match(r"[0-9a-f]+ \(\S+\) external (\S+)$", line):
                defined.add(c_name(mm.group(1)))
        # llvm-nm names a library by its short name: libSystem for /usr/lib/libSystem.B.dylib.
        ours = {k.rsplit("/", 1)[-1].split(".")[0]: set(v) for k, v in s.undefined.items()}
        assert ours == undefined, f"{where} ({arch})"
        assert set(s.defined_external) == defined, f"{where} ({arch})"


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


def test_the_windows_checks_flag_a_dll_that_breaks_them():
    good = Pe(IMAGE_FILE_MACHINE_AMD64, IMAGE_FILE_DLL, ["fmi2DoStep"], 1, {"KERNEL32.dll": ["HeapAlloc"]})
    assert pe_violations(good, 800_000) == []
    bad = Pe(
        0x14C,
        0,
        ["fmi2DoStep"],
        3,
        {"KERNEL32.dll": ["HeapAlloc"], "libgcc_s_seh-1.dll": ["_Unwind_Resume"], "VCRUNTIME140.dll": ["memcpy"]},
    )
    assert pe_violations(bad, 3_000_000) == [
        "is for machine 0x14c, not x86_64 (0x8664)",
        "is not marked as a DLL",
        "imports memcpy from VCRUNTIME140.dll, which is not a DLL of Windows 10",
        "imports _Unwind_Resume from libgcc_s_seh-1.dll, which is not a DLL of Windows 10",
        "exports 2 functions by ordinal only",
        "is 3000000 bytes, more than 2000000",
    ]


def _slice(arch: str, **changes) -> MachOSlice:
    fields: dict = dict(
        architecture=arch,
        flags=MH_TWOLEVEL,
        install_name="@rpath/libx.dylib",
        dylibs=[LIBSYSTEM],
        exports=["fmi2DoStep"],
        defined_external=["fmi2DoStep"],
        undefined={LIBSYSTEM: ["malloc"]},
        min_macos=(11, 0, 0),
        code_signature=arch == "arm64",
        signature_mismatches=0,
    )
    fields.update(changes)
    return MachOSlice(**fields)


def test_the_macos_checks_flag_a_dylib_that_breaks_them():
    good = MachO(True, ["x86_64", "arm64"], [_slice("x86_64"), _slice("arm64")])
    assert macho_violations(good, 1_500_000) == []
    assert (
        macho_violations(
            MachO(True, ["x86_64", "arm64"], [_slice("x86_64", min_macos=(10, 12, 0)), _slice("arm64")]), 1
        )
        == []
    )
    bad = MachO(
        True,
        ["x86_64", "x86_64"],
        [
            _slice("x86_64", min_macos=(13, 0, 0), install_name="/home/me/target/libx.dylib"),
            _slice(
                "arm64",
                dylibs=[LIBSYSTEM, "/usr/lib/libiconv.2.dylib"],
                undefined={LIBSYSTEM: ["malloc"], "/usr/lib/libiconv.2.dylib": ["iconv"], "flat lookup": ["sin"]},
                code_signature=False,
            ),
        ],
    )
    assert macho_violations(bad, 2_500_000) == [
        "holds x86_64, x86_64, not x86_64 and arm64",
        "its x86_64 slice needs macOS 13.0.0, but must load on macOS 11.0",
        "its x86_64 slice has the install name /home/me/target/libx.dylib, a path of the machine that built it",
        "has a slice declared x86_64 that is arm64",
        "its arm64 slice loads /usr/lib/libSystem.B.dylib, /usr/lib/libiconv.2.dylib, not only /usr/lib/libSystem.B.dylib",
        "its arm64 slice takes iconv from /usr/lib/libiconv.2.dylib, not from /usr/lib/libSystem.B.dylib",
        "its arm64 slice takes sin from flat lookup, not from /usr/lib/libSystem.B.dylib",
        "its arm64 slice has no code signature, without which macOS on arm64 does not load it",
        "is 2500000 bytes, more than 2000000",
    ]
    tampered = MachO(True, ["x86_64", "arm64"], [_slice("x86_64"), _slice("arm64", signature_mismatches=3)])
    assert macho_violations(tampered, 1) == [
        "its arm64 slice has a code signature that does not match 3 of its pages, so macOS does not load it"
    ]
    thin = MachO(False, [], [_slice("x86_64", min_macos=None)])
    assert macho_violations(thin, 1) == [
        "is not a universal file",
        "holds one architecture, not x86_64 and arm64",
        "its x86_64 slice needs macOS not stated, but must load on macOS 11.0",
    ]


def test_the_export_trie_reader_follows_every_edge():
    # The trie of "_a", "_ab", "_b": root --"_"--> n1; n1 --"a"--> n2 (terminal, --"b"--> n3), --"b"--> n4.
    def node(terminal: bool, edges: list[tuple[str, int]]) -> bytes:
        out = b"\x02\x00\x10" if terminal else b"\x00"  # terminal info: flags 0, address 0x10
        out += bytes([len(edges)])
        for label, child in edges:
            out += label.encode() + b"\0" + bytes([child])
        return out

    # Node sizes do not depend on the child offsets (each below 128): lay them out, then fill in.
    shape = [(False, ["_"]), (False, ["a", "b"]), (True, ["b"]), (True, []), (True, [])]
    children = [[1], [2, 4], [3], [], []]
    sizes = [len(node(t, [(lbl, 0) for lbl in e])) for t, e in shape]
    at = [sum(sizes[:i]) for i in range(len(sizes))]
    blob = b"".join(node(t, [(lbl, at[c]) for lbl, c in zip(e, kids)]) for (t, e), kids in zip(shape, children))
    assert _export_trie(blob) == ["_a", "_ab", "_b"]
    assert _export_trie(b"") == []


def test_the_maths_check_names_each_import_and_its_source():
    elf = Elf(
        [
            Symbol("sin", False, False, "GLIBC_2.2.5", "libm.so.6"),
            Symbol("memcpy", False, False, "GLIBC_2.14", "libc.so.6"),
            Symbol("cos", True, False, None),  # defined in the library itself: no import
        ],
        [],
    )
    assert maths_imports(elf) == {"libm.so.6": {"sin"}}
    pe = Pe(IMAGE_FILE_MACHINE_AMD64, IMAGE_FILE_DLL, [], 0, {"api-ms-win-crt-math-l1-1-0.dll": ["pow", "_CIpow"]})
    assert maths_imports(pe) == {"api-ms-win-crt-math-l1-1-0.dll": {"pow", "_CIpow"}}
    mac = MachO(True, ["arm64"], [_slice("arm64", undefined={LIBSYSTEM: ["malloc", "__sincos_stret", "expf"]})])
    assert maths_imports(mac) == {f"{LIBSYSTEM} (arm64 slice)": {"__sincos_stret", "expf"}}
    for name in ("sin", "sinf", "sinl", "sincos", "atan2", "powf", "lgammal", "exp10", "__exp10", "__exp_finite"):
        assert name in MATHS_FUNCTIONS, name
    assert not {"memcpy", "malloc", "abort", "fmi2DoStep"} & MATHS_FUNCTIONS
