"""Every script under benchmarks/ compiles, and every script a README cites exists.

The benchmark scripts run only when someone regenerates a figure; a syntax
error there would otherwise surface the day a figure is needed.
"""
from __future__ import annotations

import re

import pytest

from benchmark_modules import BENCHMARKS_DIR

SCRIPTS = sorted(p for p in BENCHMARKS_DIR.rglob("*.py") if "_work" not in p.parts)


@pytest.mark.parametrize("path", SCRIPTS, ids=[str(p.relative_to(BENCHMARKS_DIR)) for p in SCRIPTS])
def test_benchmark_script_compiles(path):
    compile(path.read_text(encoding="utf-8"), str(path), "exec")


def _cited(experiments=False):
    """The scripts the READMEs cite; with `experiments` also docs/experiments/README.md's (some of
    which exist only in its patches)."""
    cited = set()
    readmes = [BENCHMARKS_DIR / "adhoc" / "README.md", BENCHMARKS_DIR.parent / "BENCHMARKS.md",
               BENCHMARKS_DIR.parent / "docs" / "tuning_history.md"]
    if experiments:
        readmes.append(BENCHMARKS_DIR.parent / "docs" / "experiments" / "README.md")
    for readme in readmes:
        cited |= set(re.findall(r"benchmarks/[\w/]+\.py", readme.read_text(encoding="utf-8")))
    return cited


def test_scripts_the_readmes_cite_exist():
    cited = _cited()
    assert cited
    missing = sorted(c for c in cited if not (BENCHMARKS_DIR.parent / c).is_file())
    assert not missing, f"cited but not in the repo: {missing}"


def test_every_adhoc_script_is_cited_or_imported_by_one_that_is():
    # benchmarks/adhoc keeps only what a figure depends on: each script is run by a cited command,
    # or is a module such a script imports
    adhoc = BENCHMARKS_DIR / "adhoc"
    cited = {BENCHMARKS_DIR.parent / c for c in _cited(experiments=True)}
    imported = set()
    for script in cited:
        if script.is_file() and script.parent == adhoc:
            imported |= set(re.findall(r"^\s*(?:import|from)\s+(\w+)", script.read_text(encoding="utf-8"), re.M))
    orphans = sorted(p.name for p in adhoc.glob("*.py") if p not in cited and p.stem not in imported)
    assert not orphans, f"adhoc scripts no README or note cites: {orphans}"
