"""The docs are for users: the tutorial runs as written, no page holds a dated log, and the site builds
with ``mkdocs build --strict``."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
DATE = re.compile(r"\b20\d\d-\d\d-\d\d\b")


def test_the_getting_started_tutorial_runs_as_written(capsys):
    blocks = re.findall(r"```python\n(.*?)```", (DOCS / "getting-started.md").read_text(), flags=re.S)
    assert len(blocks) >= 4
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, "getting-started.md", "exec"), namespace)
    printed = capsys.readouterr().out
    assert "epuck_0" in printed and "announcement" in printed and "shutdown" in printed


def test_no_page_or_source_file_holds_a_date():
    """Dated measurements go to bench/results.csv and the results directories; docs state current figures."""
    files = [*DOCS.rglob("*.md"), ROOT / "README.md"]
    files += [p for package in ("swarm_env", "agents", "train") for p in (ROOT / package).rglob("*.py")]
    dated = [f"{p.relative_to(ROOT)}: {m.group()}" for p in files for m in DATE.finditer(p.read_text())]
    assert dated == []


@pytest.mark.skipif(shutil.which("mkdocs", path=str(Path(sys.executable).parent)) is None,
                    reason="mkdocs is not installed (the [dev] extra installs it)")
def test_the_site_builds_strictly(tmp_path):
    mkdocs = shutil.which("mkdocs", path=str(Path(sys.executable).parent))
    result = subprocess.run([mkdocs, "build", "--strict", "--site-dir", str(tmp_path / "site")], cwd=ROOT,
                            capture_output=True, text=True, timeout=600, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert result.returncode == 0, result.stderr[-4000:]
    assert (tmp_path / "site" / "reference" / "simulator" / "index.html").is_file()
