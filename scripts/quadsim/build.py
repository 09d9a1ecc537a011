"""The FMUs a run needs: built with scripts/build-fmus when missing or older than the sources."""

from __future__ import annotations

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU_DIR = os.path.join(ROOT, "build", "fmu")
CONTROLLER_FMU = os.path.join(FMU_DIR, "QuadrotorController.fmu")
PLANT_FMU = os.path.join(FMU_DIR, "QuadrotorPlant.fmu")
FMUS = (CONTROLLER_FMU, PLANT_FMU)
FMI3_DIR = os.path.join(FMU_DIR, "fmi3")
"""The FMI 3.0 archives of the same models (``scripts/fly run --fmi 3``)."""
CONTROLLER_FMU3 = os.path.join(FMI3_DIR, "QuadrotorController.fmu")
PLANT_FMU3 = os.path.join(FMI3_DIR, "QuadrotorPlant.fmu")
NATIVE_LOOP = os.path.join(ROOT, "build", "lib", "libquadsim_cosim_loop.so")
"""The master's native stepping loop (crate cosim_loop), built by scripts/build-fmus with the FMUs."""
BUILT = (*FMUS, CONTROLLER_FMU3, PLANT_FMU3, NATIVE_LOOP)

# What the FMUs are built from: the FMI layers, both models, the shared-library crates, the
# packager, the manifests.
CRATES = (
    "fmi2",
    "fmi3",
    "plant_fmu",
    os.path.join("fmus", "controller"),
    os.path.join("fmus", "plant"),
    os.path.join("fmus", "controller3"),
    os.path.join("fmus", "plant3"),
    os.path.join("scripts", "fmutool"),
    "cosim_loop",
)
SOURCE_TREES = ("src", *(os.path.join(c, "src") for c in CRATES))
# The documentation and the licence texts are packaged into every FMU (scripts/fmutool).
PACKAGED_FILES = (
    *(os.path.join("docs", f"{name}.md") for name in ("controller", "plant", "paper", "errata")),
    "LICENSE-MIT",
    "LICENSE-APACHE",
    os.path.join("scripts", "fmutool", "licenses", "llvm-libunwind-LICENSE.TXT"),
    os.path.join("scripts", "fmutool", "licenses", "mingw-w64-COPYING.TXT"),
    os.path.join("scripts", "fmutool", "licenses", "zig-LICENSE.TXT"),
)
# The build script of both FMU libraries (their exports), and the build itself.
BUILD_FILES = (os.path.join("fmus", "build.rs"), os.path.join("scripts", "build-fmus"))
SOURCE_FILES = (
    "Cargo.toml",
    "Cargo.lock",
    *(os.path.join(c, "Cargo.toml") for c in CRATES),
    *BUILD_FILES,
    *PACKAGED_FILES,
)


class BuildError(RuntimeError):
    pass


def newest_source(root: str = ROOT) -> tuple[float, str]:
    """(mtime, path) of the newest source file."""
    newest = (0.0, "")
    for tree in SOURCE_TREES:
        for dirpath, _, files in os.walk(os.path.join(root, tree)):
            for f in files:
                p = os.path.join(dirpath, f)
                try:
                    m = os.stat(p).st_mtime
                except OSError:
                    continue
                if m > newest[0]:
                    newest = (m, p)
    for f in SOURCE_FILES:
        p = os.path.join(root, f)
        if os.path.exists(p):
            m = os.stat(p).st_mtime
            if m > newest[0]:
                newest = (m, p)
    return newest


def stale_reason(root: str = ROOT) -> str | None:
    """Why the FMUs need a build, or None if they are up to date."""
    built = [os.path.join(root, os.path.relpath(p, ROOT)) for p in BUILT]
    missing = [p for p in built if not os.path.exists(p)]
    if missing:
        return f"{os.path.relpath(missing[0], root)} is missing"
    oldest = min(os.stat(p).st_mtime for p in built)
    m, src = newest_source(root)
    if m > oldest:
        return f"{os.path.relpath(src, root)} is newer than the FMUs"
    return None


def ensure_fmus(quiet: bool = False, fmi: int = 2) -> tuple[str, str]:
    """Builds the FMUs if needed (scripts/build-fmus) and returns the paths of the controller and
    plant archives of FMI version ``fmi`` (2 or 3)."""
    reason = stale_reason()
    if reason:
        if not quiet:
            print(f"building the FMUs ({reason}): scripts/build-fmus", file=sys.stderr, flush=True)
        proc = subprocess.run([os.path.join(ROOT, "scripts", "build-fmus")], cwd=ROOT, stdout=sys.stderr)
        if proc.returncode != 0:
            raise BuildError(f"scripts/build-fmus failed with exit code {proc.returncode}")
        still = stale_reason()
        if still and not quiet:
            print(f"warning: after scripts/build-fmus, {still}", file=sys.stderr, flush=True)
    return (CONTROLLER_FMU3, PLANT_FMU3) if fmi == 3 else (CONTROLLER_FMU, PLANT_FMU)
