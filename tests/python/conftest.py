"""Shared fixtures: the packaged FMUs (built by scripts/build-fmus before pytest runs)."""

import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

FMU_DIR = ROOT / "build" / "fmu"


def _fmu(name):
    path = FMU_DIR / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run scripts/build-fmus (scripts/test does).")
    return str(path)


@pytest.fixture(scope="session")
def controller_fmu():
    return _fmu("QuadrotorController")


@pytest.fixture(scope="session")
def plant_fmu():
    return _fmu("QuadrotorPlant")
