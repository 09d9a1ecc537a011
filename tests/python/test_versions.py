"""One version: the crates', each FMU's modelDescription ``version``, and a CHANGELOG.md section.

The version is written once, as ``[workspace.package] version`` in Cargo.toml; every crate of
the workspace takes it (``version.workspace = true``) and fmutool writes it into both model
descriptions from the model crate's ``CARGO_PKG_VERSION``. CHANGELOG.md follows Keep a
Changelog: an ``[Unreleased]`` section on top, then one section per version, newest first.
"""

from __future__ import annotations

import pathlib
import re
import tomllib
import xml.etree.ElementTree as ET
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEMVER = re.compile(r"^(0|[1-9]\d*)\.(0|[1-9]\d*)\.(0|[1-9]\d*)$")
SECTION = re.compile(r"^## \[([^\]]+)\](?: - (\d{4}-\d{2}-\d{2}))?\s*$", re.MULTILINE)


def workspace_version() -> str:
    return tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["package"]["version"]


def changelog_sections() -> list[tuple[str, str | None]]:
    return [(m.group(1), m.group(2)) for m in SECTION.finditer((ROOT / "CHANGELOG.md").read_text())]


def test_the_version_is_semantic() -> None:
    assert SEMVER.match(workspace_version()), workspace_version()


def test_every_workspace_crate_takes_the_workspace_version() -> None:
    members = tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["members"]
    for member in members:
        package = tomllib.loads((ROOT / member / "Cargo.toml").read_text())["package"]
        assert package.get("version") == {"workspace": True}, (
            f"{member}/Cargo.toml: write `version.workspace = true`, not a version of its own"
        )


def test_the_python_project_carries_the_crate_version_and_the_quadsim_command() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["version"] == workspace_version()
    module, _, function = project["scripts"]["quadsim"].partition(":")
    import importlib

    assert callable(getattr(importlib.import_module(module), function))


@pytest.mark.parametrize("model", ["QuadrotorController", "QuadrotorPlant"])
def test_the_committed_model_description_carries_the_crate_version(model) -> None:
    root = ET.parse(ROOT / "modelDescription" / f"{model}.xml").getroot()
    assert root.get("version") == workspace_version()
    assert f" {workspace_version()} " in (root.get("generationTool") or "")


def test_the_packaged_fmus_carry_the_crate_version(controller_fmu, plant_fmu) -> None:
    for fmu in (controller_fmu, plant_fmu):
        with zipfile.ZipFile(fmu) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        assert root.get("version") == workspace_version(), fmu


def test_the_changelog_has_a_section_for_the_version() -> None:
    sections = changelog_sections()
    assert sections and sections[0] == ("Unreleased", None), "CHANGELOG.md starts with `## [Unreleased]`"
    released = sections[1:]
    versions = [v for v, _ in released]
    assert workspace_version() in versions, f"CHANGELOG.md has no `## [{workspace_version()}] - DATE` section"
    for version, date in released:
        assert SEMVER.match(version), f"CHANGELOG.md: {version} is not a semantic version"
        assert date, f"CHANGELOG.md: `## [{version}]` has no date (`## [{version}] - YYYY-MM-DD`)"
    keys = [tuple(int(x) for x in v.split(".")) for v in versions]
    assert keys == sorted(keys, reverse=True) and len(set(keys)) == len(keys), "newest version first, each once"
    assert versions[0] == workspace_version(), "the newest section is the crates' version"
    assert versions[-1] == "0.1.0"
