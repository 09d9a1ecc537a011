"""What the FMUs declare about themselves, read from their ``modelDescription.xml`` (fmpy's
``read_model_description``): the controller's algorithms and every enumeration, with item names,
values and descriptions in the FMU's order (increasing item value).

Nothing here keeps a list of its own: an algorithm added to the controller FMU appears in
``scripts/fly list``, ``--algorithms all``, the reports and the figures without a Python edit.
Each file is read once per process and content (the cache is keyed by path, modification time
and size, so a rebuilt FMU is read again).
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .build import CONTROLLER_FMU

if TYPE_CHECKING:
    from collections.abc import Iterable

    from fmpy.model_description import ModelDescription

ALGORITHM_TYPE = "Algorithm"
"""The controller FMU's enumeration type of its ``algorithm`` parameter."""

REFERENCE_COLOR = "black"
"""The reference in every figure; the algorithms take the palette's colours."""

PALETTE = "tab10"
"""matplotlib's qualitative colour map: algorithm k (in the FMU's order) gets its k-th colour."""


class ModelDescriptionError(RuntimeError):
    """An FMU that cannot be read or lacks what the tools need (one line)."""


@dataclass(frozen=True)
class Item:
    """One item of an FMI 2.0 enumeration type."""

    name: str
    value: int
    description: str


@functools.lru_cache(maxsize=16)
def _read(path: str, mtime_ns: int, size: int) -> ModelDescription:
    from fmpy import read_model_description

    return read_model_description(path)


def model_description(path: str) -> ModelDescription:
    """fmpy's ModelDescription of an FMU (or a modelDescription.xml), read once per content."""
    path = os.path.abspath(path)
    try:
        st = os.stat(path)
    except OSError as e:
        raise ModelDescriptionError(f"cannot read {path}: {e.strerror or e}") from None
    return _read(path, st.st_mtime_ns, st.st_size)


def _items(declared_type: Any) -> tuple[Item, ...]:
    items = [Item(str(i.name), int(i.value), str(i.description or "")) for i in declared_type.items]
    return tuple(sorted(items, key=lambda i: i.value))


def enumeration(path: str, type_name: str) -> tuple[Item, ...]:
    """The items of the enumeration type ``type_name`` declared by the FMU, by increasing value."""
    for t in model_description(path).typeDefinitions:
        if t.name == type_name and t.type == "Enumeration":
            return _items(t)
    raise ModelDescriptionError(f"{os.path.basename(path)} declares no enumeration type {type_name!r}")


def enumerations(path: str) -> dict[str, tuple[Item, ...]]:
    """Every enumeration type of the FMU: type name -> items by increasing value."""
    return {t.name: _items(t) for t in model_description(path).typeDefinitions if t.type == "Enumeration"}


def variable_items(path: str, variable: str) -> tuple[Item, ...]:
    """The items of an Enumeration variable (by its name) of the FMU, by increasing value."""
    for v in model_description(path).modelVariables:
        if v.name == variable:
            if v.type != "Enumeration" or v.declaredType is None:
                raise ModelDescriptionError(f"{os.path.basename(path)}: {variable} is not an Enumeration")
            return _items(v.declaredType)
    raise ModelDescriptionError(f"{os.path.basename(path)} has no variable {variable!r}")


def item_value(path: str, variable: str, name: str) -> int:
    """The value of item ``name`` of an Enumeration variable (for importers that set Integers)."""
    for i in variable_items(path, variable):
        if i.name == name:
            return i.value
    raise ModelDescriptionError(f"{os.path.basename(path)}: {variable} has no item {name!r}")


def algorithms(controller_fmu: str | None = None) -> tuple[Item, ...]:
    """The controller FMU's algorithms (``build/fmu/QuadrotorController.fmu`` by default), in
    its order."""
    return enumeration(controller_fmu or CONTROLLER_FMU, ALGORITHM_TYPE)


def algorithm_names(controller_fmu: str | None = None) -> list[str]:
    return [i.name for i in algorithms(controller_fmu)]


def ordered(names: Iterable[str], controller_fmu: str | None = None) -> list[str]:
    """``names`` in the controller FMU's order; names the FMU does not know come last, by name."""
    rank = {a: k for k, a in enumerate(algorithm_names(controller_fmu))}
    return sorted(names, key=lambda a: (rank.get(a, len(rank)), a))


def color(algorithm: str, controller_fmu: str | None = None) -> str:
    """The algorithm's plot colour: the palette's colour at its position in the FMU's list (the
    same in every figure of every run); grey for a name the FMU does not know."""
    names = algorithm_names(controller_fmu)
    if algorithm not in names:
        return "#888888"
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    cmap = colormaps[PALETTE]
    return str(to_hex(cmap(names.index(algorithm) % cmap.N)))


TUNING_TOOL = "quadsim"
"""The ``name`` of the ``<Tool>`` annotation under which a parameter's ScalarVariable carries
its tuning box (``fmi2::variables::TUNING_TOOL``, written by ``fmutool``)."""


@dataclass(frozen=True)
class TuningBox:
    """One parameter's tuning box, as its declaration gives it (``.tune_log(low, high)``,
    ``.tune_linear``, ``.tune_items()`` in the law's file): a Real in [low, high] on a log scale
    or not, or an Enumeration among ``choices``; ``group`` is the algorithm whose gains it is."""

    variable: str
    group: str
    low: float = 0.0
    high: float = 0.0
    log: bool = True
    choices: tuple[str, ...] = ()


def _xml_text(path: str) -> bytes:
    import zipfile

    if zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as z:
            return z.read("modelDescription.xml")
    with open(path, "rb") as f:
        return f.read()


@functools.lru_cache(maxsize=16)
def _tuning_boxes(path: str, mtime_ns: int, size: int) -> tuple[TuningBox, ...]:
    import xml.etree.ElementTree as ET

    where = os.path.basename(path)
    try:
        root = ET.fromstring(_xml_text(path))
    except (OSError, KeyError, ET.ParseError) as e:
        raise ModelDescriptionError(f"cannot read the model description of {where}: {e}") from None
    out = []
    for sv in root.iter("ScalarVariable"):
        for tool in sv.findall(f"Annotations/Tool[@name='{TUNING_TOOL}']"):
            t = tool.find("Tuning")
            if t is None:
                continue
            name = sv.get("name", "")
            a = t.attrib
            try:
                if "choices" in a:
                    box = TuningBox(name, a["group"], choices=tuple(a["choices"].split()))
                else:
                    if a["log"] not in ("true", "false"):
                        raise ValueError(f"log={a['log']!r}")
                    box = TuningBox(name, a["group"], float(a["low"]), float(a["high"]), a["log"] == "true")
            except (KeyError, ValueError) as e:
                raise ModelDescriptionError(f"{where}: the tuning box of {name} is malformed ({e})") from None
            out.append(box)
    return tuple(out)


def tuning_boxes(path: str) -> tuple[TuningBox, ...]:
    """Every tuning box the FMU (or a modelDescription.xml) declares, in the order of its
    ``<ModelVariables>`` (fmpy keeps no variable annotations, so the XML is read here)."""
    path = os.path.abspath(path)
    try:
        st = os.stat(path)
    except OSError as e:
        raise ModelDescriptionError(f"cannot read {path}: {e.strerror or e}") from None
    return _tuning_boxes(path, st.st_mtime_ns, st.st_size)


ALGORITHM_VARIABLE = "algorithm"
"""The controller FMU's parameter whose items are the algorithms."""

FAMILY_STATE_OF_THE_ART = "state_of_the_art"
"""The family of the laws quadrotor practitioners fly today (the registry's third column)."""


@functools.lru_cache(maxsize=16)
def _item_groups(path: str, mtime_ns: int, size: int, variable: str) -> dict[str, str]:
    import xml.etree.ElementTree as ET

    where = os.path.basename(path)
    try:
        root = ET.fromstring(_xml_text(path))
    except (OSError, KeyError, ET.ParseError) as e:
        raise ModelDescriptionError(f"cannot read the model description of {where}: {e}") from None
    out: dict[str, str] = {}
    for sv in root.iter("ScalarVariable"):
        if sv.get("name") != variable:
            continue
        for g in sv.findall(f"Annotations/Tool[@name='{TUNING_TOOL}']/ItemGroups/ItemGroup"):
            try:
                out[g.attrib["item"]] = g.attrib["group"]
            except KeyError as e:
                raise ModelDescriptionError(f"{where}: an item group of {variable} lacks {e}") from None
    return out


def families(controller_fmu: str | None = None) -> dict[str, str]:
    """Each algorithm's family as the controller FMU declares it (``paper``, ``baseline``,
    ``state_of_the_art``: the registry's rows, ``control/algorithms.rs``); empty when the FMU
    declares none."""
    path = os.path.abspath(controller_fmu or CONTROLLER_FMU)
    try:
        st = os.stat(path)
    except OSError as e:
        raise ModelDescriptionError(f"cannot read {path}: {e.strerror or e}") from None
    return dict(_item_groups(path, st.st_mtime_ns, st.st_size, ALGORITHM_VARIABLE))


def state_of_the_art(controller_fmu: str | None = None) -> list[str]:
    """The algorithms of the family ``state_of_the_art``, in the FMU's order."""
    fam = families(controller_fmu)
    return [a for a in algorithm_names(controller_fmu) if fam.get(a) == FAMILY_STATE_OF_THE_ART]
