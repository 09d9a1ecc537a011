"""A copy of an FMI 2.0 FMU whose Enumeration variables are declared as Integer.

libcosim (libcosimpy 0.0.6) and ecos (ecospy 0.7.2) do not support FMI 2.0 Enumeration
variables: libcosim warns "FMI 2.0 Enumeration variable type not supported, variable with name
... will be ignored" (open-simulation-platform/libcosim#246; the ignoring since libcosim#252), ecos drops
them without a word. Either way our Enumeration parameters (the controller's ``algorithm``,
``trajectory``, ``adaptation``; the plant's ``payload_model``, ``wind_model``, ``rotor_model``)
cannot be set, so Case 2 (``trajectory = case2``) cannot be flown with the FMUs as shipped.

In FMI 2.0 an Enumeration is read and written with fmi2GetInteger/fmi2SetInteger by its value
reference, so declaring the same variable as ``<Integer start=.../>`` changes nothing for the
binary: an importer that sets this Integer makes exactly the call an Enumeration setter makes.
The copy keeps every other archive entry byte for byte (same binary, same GUID, same value
references); only modelDescription.xml changes.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

from lxml import etree

# Attributes an Integer element may carry (FMI 2.0, fmi2ScalarVariable.xsd); an Enumeration's
# declaredType names an enumeration type, which an Integer may not reference, so it is dropped.
_INTEGER_ATTRIBUTES = ("quantity", "min", "max", "start")


def enumerations_as_integers(src: str | Path, dst: str | Path) -> list[str]:
    """Writes ``dst``: ``src`` with its Enumeration variables declared as Integer. Returns the
    names of the retyped variables."""
    src, dst = Path(src), Path(dst)
    with zipfile.ZipFile(src) as zin:
        root = etree.fromstring(zin.read("modelDescription.xml"))
        retyped = []
        for sv in root.iter("ScalarVariable"):
            enum = sv.find("Enumeration")
            if enum is None:
                continue
            integer = etree.Element("Integer")
            for name in _INTEGER_ATTRIBUTES:
                if name in enum.attrib:
                    integer.set(name, enum.get(name))
            integer.tail = enum.tail
            sv.replace(enum, integer)
            retyped.append(sv.get("name"))
        xml = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
        dst.parent.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
            for info in zin.infolist():
                data = xml if info.filename == "modelDescription.xml" else zin.read(info)
                zout.writestr(info, data)
    return retyped
