"""The import contract of ``scripts/quadsim``: every module imports only modules of lower layers
(the command line at the top, shared helpers at the bottom), and no module imports another's
private names (``_name``), whether by ``from M import _name`` or as ``M._name``.

Read from the source with ``ast`` (nothing is imported), imports inside functions included: a
function-level import is still a dependency. A new module gets a place in :data:`LAYERS`.
"""

from __future__ import annotations

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "scripts"
PACKAGE = "quadsim"

LAYERS: tuple[tuple[str, ...], ...] = (
    # shared helpers and data without any other module of the package
    ("common", "build", "master", "datafiles", "record", "campaign.stats", ""),
    ("modeldesc", "parameter_sets"),
    ("scenarios",),
    ("metrics", "vehicles", "ssp", "results_pages"),
    ("options", "runner", "sweep.worker"),
    ("report", "sweep.ship"),
    ("sweep.report",),
    ("sweep.run",),
    ("sweep",),
    ("sweep.bench", "golden", "campaign.flights"),
    ("campaign.tune", "bench"),
    ("campaign.compare",),
    ("campaign", "cli"),
    ("__main__",),
)
"""Bottom first. A module may import modules of lower layers only (not of its own layer).
``""`` is the package itself (``quadsim/__init__.py``)."""


def _name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(SCRIPTS / PACKAGE).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_name(p): p for p in sorted((SCRIPTS / PACKAGE).rglob("*.py"))}
RANK = {m: i for i, layer in enumerate(LAYERS) for m in layer}


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str | None:
    """The package-relative name an ``ImportFrom`` imports from (None: outside the package)."""
    if node.level == 0:
        if node.module is None or not (node.module == PACKAGE or node.module.startswith(PACKAGE + ".")):
            return None
        return node.module[len(PACKAGE) + 1 :]
    base = module.split(".") if module else []
    if not is_package:
        base = base[:-1]
    if node.level > 1:
        base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports_of(module: str) -> tuple[list[tuple[int, str]], list[tuple[int, str]]]:
    """(imported package modules, private names used across modules), each with its line."""
    path = MODULES[module]
    return imports_in(module, path.read_text(), path.name == "__init__.py")


def imports_in(
    module: str, source: str, is_package: bool = False
) -> tuple[list[tuple[int, str]], list[tuple[int, str]]]:
    """:func:`imports_of` for the source text of ``module``."""
    tree = ast.parse(source)
    deps: list[tuple[int, str]] = []
    private: list[tuple[int, str]] = []
    aliases: dict[str, str] = {}  # local name -> package module
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            target = _resolve(module, is_package, node)
            if target is None:
                continue
            for a in node.names:
                full = f"{target}.{a.name}" if target else a.name
                if full in MODULES:
                    deps.append((node.lineno, full))
                    aliases[a.asname or a.name] = full
                else:
                    deps.append((node.lineno, target))
                    if a.name.startswith("_"):
                        private.append((node.lineno, f"{target}.{a.name}"))
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name == PACKAGE or a.name.startswith(PACKAGE + "."):
                    rel = a.name[len(PACKAGE) + 1 :]
                    deps.append((node.lineno, rel))
                    if a.asname:
                        aliases[a.asname] = rel
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in aliases
            and node.attr.startswith("_")
            and not (node.attr.startswith("__") and node.attr.endswith("__"))
            and aliases[node.value.id] != module
        ):
            private.append((node.lineno, f"{aliases[node.value.id]}.{node.attr}"))
    return [(n, d) for n, d in deps if d != module], private


def test_every_module_has_a_layer() -> None:
    missing = sorted(set(MODULES) - set(RANK))
    assert not missing, f"give these modules of scripts/quadsim a layer in LAYERS: {missing}"
    gone = sorted(set(RANK) - set(MODULES))
    assert not gone, f"LAYERS names modules that do not exist: {gone}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_go_down_only(module) -> None:
    deps, _ = imports_of(module)
    up = [
        f"{MODULES[module].relative_to(ROOT)}:{line}: {module or PACKAGE} (layer {RANK[module]}) imports "
        f"{dep or PACKAGE} (layer {RANK.get(dep, '?')})"
        for line, dep in deps
        if RANK.get(dep, len(LAYERS)) >= RANK[module]
    ]
    assert not up, "an import up or sideways (move what both need into a lower module):\n" + "\n".join(up)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_private_name_crosses_a_module(module) -> None:
    _, private = imports_of(module)
    found = [f"{MODULES[module].relative_to(ROOT)}:{line}: {name}" for line, name in private]
    assert not found, "private names used outside their module (make them public or move them):\n" + "\n".join(found)


def test_the_contract_catches_what_it_forbids() -> None:
    source = (
        "from .cli import main\n"
        "def f():\n"
        "    from .sweep.run import _count\n"
        "    from . import ssp as X\n"
        "    import quadsim.runner\n"
        "    return X._Models, X.ssv_xml, X.__name__\n"
    )
    deps, private = imports_in("metrics", source)
    assert {d for _, d in deps} == {"cli", "sweep.run", "ssp", "runner"}
    assert {p for _, p in private} == {"sweep.run._count", "ssp._Models"}
    assert RANK["cli"] > RANK["metrics"]
    deps, _ = imports_in("campaign.tune", "from ..build import ROOT\nfrom . import flights as F\n", False)
    assert {d for _, d in deps} == {"build", "campaign.flights"}
    deps, _ = imports_in("sweep", "from .run import main\n", True)
    assert {d for _, d in deps} == {"sweep.run"}
