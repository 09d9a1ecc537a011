"""What a stranger gets in each packaged FMU besides the binary: the licence, the
authorship in the model description, and a documentation page whose links all stay inside the FMU.
"""

from __future__ import annotations

import pathlib
import posixpath
import re
import xml.etree.ElementTree as ET
import zipfile
from html.parser import HTMLParser

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAPER_TITLE = "ESO based adaptive neural network control for a quadrotor against wind and payload disturbances"


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.hrefs: list[str] = []
        self.text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for name, value in attrs:
            if name == "id" and value:
                self.ids.add(value)
            if name == "href" and value:
                self.hrefs.append(value)

    def handle_data(self, data: str) -> None:
        self.text.append(data)


@pytest.fixture(params=["controller_fmu", "plant_fmu"])
def fmu(request):
    return request.getfixturevalue(request.param)


def test_model_description_names_author_copyright_and_license(fmu):
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    assert root.get("author") == "The quadrotor-fmu authors"
    assert root.get("copyright") == "Copyright (c) 2026 The quadrotor-fmu authors"
    license_ = root.get("license") or ""
    assert license_.startswith("MIT OR Apache-2.0"), license_
    assert "documentation/licenses/" in license_


def test_the_licence_texts_travel_with_the_fmu(fmu):
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        entry = z.read("documentation/licenses/license.txt").decode()
        for f in ("LICENSE-MIT", "LICENSE-APACHE"):
            assert z.read(f"documentation/licenses/{f}") == (ROOT / f).read_bytes(), f
    for f in ("LLVM-LICENSE.TXT", "ZIG-LICENSE.TXT", "MINGW-W64-COPYING.TXT"):
        assert f"documentation/licenses/{f}" in names, f
    for named in ("binaries/linux64/", "binaries/win64/", "binaries/darwin64/", "mingw-w64 runtime"):
        assert named in entry, named
    assert "MIT OR Apache-2.0" in entry and "Rust standard library" in entry and "libunwind" in entry


def test_the_documentation_is_self_contained(fmu):
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        page = z.read("documentation/index.html").decode()
    p = _Links()
    p.feed(page)
    for href in p.hrefs:
        if href.startswith("#"):
            assert href[1:] in p.ids, f"{fmu}: link {href} has no target"
        else:
            assert not re.match(r"[a-z]+:", href), f"{fmu}: link {href} leaves the FMU"
            target = posixpath.normpath(posixpath.join("documentation", href))
            assert target in names, f"{fmu}: link {href} points to {target}, which the FMU does not hold"
    text = " ".join(p.text)
    assert PAPER_TITLE in text
    for n in range(1, 14):
        assert f"erratum-{n}" in p.ids, f"{fmu}: erratum {n} is not written out"
    assert "../shared" not in page
    # The conventions a user needs to connect the FMU.
    for phrase in ("z up", "Z-Y-X", "What each input"):
        assert phrase in text, f"{fmu}: no '{phrase}'"
