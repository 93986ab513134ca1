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


def test_scripts_the_readmes_cite_exist():
    cited = set()
    for readme in [BENCHMARKS_DIR / "adhoc" / "README.md", BENCHMARKS_DIR.parent / "BENCHMARKS.md",
                   BENCHMARKS_DIR.parent / "docs" / "tuning_history.md"]:
        cited |= set(re.findall(r"benchmarks/[\w/]+\.py", readme.read_text(encoding="utf-8")))
    assert cited
    missing = sorted(c for c in cited if not (BENCHMARKS_DIR.parent / c).is_file())
    assert not missing, f"cited but not in the repo: {missing}"
