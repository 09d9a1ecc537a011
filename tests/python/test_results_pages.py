"""The generated results: docs/results/*.md and the README's findings are exactly what
``scripts/fly results`` renders from the committed JSON in docs/results/data/, so no number on
them is typed by hand; and the renderer states where each number came from."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from quadsim import results_pages as R
from quadsim.campaign import stats as ST

ROOT = Path(R.ROOT)


def test_committed_pages_are_their_rendering() -> None:
    """Fails when a page or the README's findings block differs from its rendering (fix: run
    ``scripts/fly results``, after ``--refresh`` when the outputs changed)."""
    assert R.differences() == []


def test_every_data_file_says_how_it_was_measured() -> None:
    data = R.load_data()
    assert data, "no data in docs/results/data"
    for key, d in data.items():
        for field in ("source", "command", "measured", "machine", "commit", "content"):
            assert field in d, f"{key}: no {field}"
        assert d["command"].startswith("scripts/"), key
        assert d["machine"].get("cpu"), key
        if not key.startswith("tuned/"):
            assert d["machine"].get("cores"), key


def test_every_page_names_command_date_machine_and_configuration() -> None:
    data = R.load_data()
    for page, _, render in R.PAGES:
        text = render(data)
        if "No data yet" in text:
            continue
        assert "| data | measured by | date | machine | configuration |" in text, page
        for key in data:
            if f"data/{key}.json" in text:
                assert data[key]["command"] in text, (page, key)


def test_refresh_copies_outputs_with_provenance(tmp_path: Path) -> None:
    """--refresh wraps an output with its source, command, date and machine, and leaves the data
    of outputs that do not exist as they are."""
    root = tmp_path / "repo"
    shutil.copytree(ROOT / "docs", root / "docs")
    shutil.copy(ROOT / "README.md", root / "README.md")
    src = root / "results" / "case1"
    src.mkdir(parents=True)
    original = json.loads((ROOT / R.DATA_DIR / "runs" / "case1.json").read_text())["content"]
    original["seed"] = 7
    (src / "metrics.json").write_text(json.dumps(original))
    before = (root / R.DATA_DIR / "bench.json").read_text()
    assert R.refresh(root=str(root)) == ["runs/case1"]
    d = json.loads((root / R.DATA_DIR / "runs" / "case1.json").read_text())
    assert d["source"] == "results/case1/metrics.json"
    assert d["command"] == "scripts/reproduce: scripts/fly run case1 --algorithms all"
    assert d["content"]["seed"] == 7
    assert (root / R.DATA_DIR / "bench.json").read_text() == before
    # the page follows the data; the committed page now differs, so the check says so
    assert "docs/results/paper-scenarios.md" in R.differences(str(root))
    R.write(str(root))
    assert R.differences(str(root)) == []
    assert "seed 7" in (root / "docs" / "results" / "paper-scenarios.md").read_text()


def test_a_page_typed_by_hand_is_found(tmp_path: Path) -> None:
    root = tmp_path / "repo"
    shutil.copytree(ROOT / "docs", root / "docs")
    shutil.copy(ROOT / "README.md", root / "README.md")
    (root / "docs" / "results" / "notes.md").write_text("# Notes\n\n0.0728 m\n")
    page = root / "docs" / "results" / "benchmarks.md"
    page.write_text(page.read_text().replace("| met |", "| MET |", 1))
    assert R.differences(str(root)) == ["docs/results/benchmarks.md", "docs/results/notes.md"]


@pytest.mark.parametrize("seeds", [5, 30])
def test_findings_say_what_the_seed_count_can_show(seeds: int) -> None:
    data = R.load_data()
    key = "compare" if "compare" in data else "compare-quick"
    d = json.loads(json.dumps(data[key]))
    d["content"]["seeds"] = seeds
    text = "\n".join(R.findings({key: d}))
    assert ("no claim can be significant" in text) == (seeds < ST.MIN_SEEDS_FOR_A_VERDICT)
    assert text.startswith("**")


def test_readme_block_is_required(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="findings block"):
        R.readme_with_findings("# no block\n", {})


def test_results_command_checks(tmp_path: Path) -> None:
    """``scripts/fly results --check`` exits 0 on the committed tree."""
    from quadsim import cli

    assert os.path.exists(ROOT / R.RESULTS_DOCS / "README.md")
    assert cli.main(["results", "--check"]) == 0


def test_a_rerun_that_only_times_differently_changes_nothing(tmp_path: Path) -> None:
    """scripts/reproduce run again gives the same results with other wall times: the data and its
    provenance stay as they are."""
    root = tmp_path / "repo"
    shutil.copytree(ROOT / "docs", root / "docs")
    src = root / "results" / "case2"
    src.mkdir(parents=True)
    content = json.loads((ROOT / R.DATA_DIR / "runs" / "case2.json").read_text())["content"]
    for v in content["algorithms"].values():
        v["wall_seconds"] *= 3
        v["real_time_factor"] /= 3
    (src / "metrics.json").write_text(json.dumps(content))
    assert R.refresh(root=str(root)) == []
    content["algorithms"]["ladrc"]["rmse"]["x"] += 1e-12
    (src / "metrics.json").write_text(json.dumps(content))
    assert R.refresh(root=str(root)) == ["runs/case2"]
