"""Progress in a log: without a terminal, one plain line per tenth of the flights, never a bar's
carriage-return redraws; every command that shows progress (sweep, tune, compare, and so
``scripts/reproduce`` and ``scripts/campaign``) goes through ``quadsim.common.progress_bar``.
"""

from __future__ import annotations

import ast
import io
import pathlib

import pytest

from quadsim import common

PACKAGE = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "quadsim"


@pytest.mark.parametrize("total, chunk", [(37, 1), (37, 5), (3, 1), (1000, 7), (10, 10)])
def test_one_line_per_tenth(total, chunk) -> None:
    out = io.StringIO()
    bar = common.LineProgress(total, "compare", file=out)
    done = 0
    while done < total:
        k = min(chunk, total - done)
        bar.update(k)
        done += k
    bar.close()
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    assert len(lines) == 10, lines
    assert [line.split("(")[1].split(" %")[0] for line in lines] == [str(p) for p in range(10, 101, 10)]
    assert lines[-1].startswith(f"compare: {total}/{total} flights (100 %")


def test_without_a_terminal_the_progress_is_lines(capsys) -> None:
    # pytest's captured stderr is not a terminal
    assert isinstance(common.progress_bar(5, "sweep", True), common.LineProgress)
    assert common.progress_bar(5, "sweep", False) is None


def test_every_progress_display_is_the_common_one() -> None:
    """No other module of the package draws a bar of its own (tqdm) or redraws a line (\\r)."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "common.py" and path.parent == PACKAGE:
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module or ""]
            if any(n.split(".")[0] == "tqdm" for n in names):
                found.append(f"{path.relative_to(PACKAGE)}:{getattr(node, 'lineno', '?')}: imports tqdm")
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and "\r" in node.value:
                found.append(f"{path.relative_to(PACKAGE)}:{node.lineno}: writes a carriage return")
    assert not found, "show progress through quadsim.common.progress_bar:\n" + "\n".join(found)
