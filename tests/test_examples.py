"""Every Python example runs as a script: the blocks of the README and docs/, and examples/*.py.

Each runs in a fresh interpreter in an empty folder, with warnings turned into
errors, as a user would run it (``python example.py``); a script that starts
worker processes without ``if __name__ == "__main__":`` fails here.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SCRIPTS = sorted((ROOT / "examples").glob("*.py"))
BLOCK = re.compile(r"```python\n(.*?)```", re.DOTALL)


def examples() -> list[tuple[str, str]]:
    found = []
    for doc in DOCUMENTS:
        for i, code in enumerate(BLOCK.findall(doc.read_text(encoding="utf-8"))):
            found.append((f"{doc.name}#{i}", code))
    return found


def _run(script: Path, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"}
    return subprocess.run(
        [sys.executable, "-W", "error", str(script)], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def test_there_are_examples():
    names = [name for name, _ in examples()]
    assert any(n.startswith("README.md") for n in names)
    assert len(names) >= 3 and len(SCRIPTS) >= 4


@pytest.mark.parametrize(("name", "code"), examples(), ids=[name for name, _ in examples()])
def test_documented_example_runs_as_a_script(name, code, tmp_path):
    script = tmp_path / "example.py"
    script.write_text(code, encoding="utf-8")
    proc = _run(script, tmp_path)
    assert proc.returncode == 0, f"{name}:\n{proc.stderr[-2000:]}"


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.name for s in SCRIPTS])
def test_example_script_runs(script, tmp_path):
    text = script.read_text(encoding="utf-8")
    assert 'if __name__ == "__main__":' in text, "examples run their work under the main guard"
    proc = _run(script, tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip(), "an example says what it found"
    # what it says it wrote is there
    for name in re.findall(r"wrote (.+)", proc.stdout):
        for path in name.split(", "):
            assert (tmp_path / path.strip()).stat().st_size > 0
