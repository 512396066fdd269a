"""Every Python example runs as a script: the blocks of the README and docs/, and examples/*.py.

Each runs in its own process in an empty folder, with warnings turned into errors,
as a user would run it (``python example.py``); a script that starts worker
processes without ``if __name__ == "__main__":`` fails here. The processes are
forked from one interpreter that has imported the package (tests/_example_runner.py),
so that each example does not spend its time on the imports.
"""

from __future__ import annotations

import json
import os
import re
import select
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


class _Runner:
    """The example runner of this worker: one request, one exit status."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc

    def __call__(self, script: Path, cwd: Path) -> subprocess.CompletedProcess:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps({"script": str(script), "cwd": str(cwd)}) + "\n")
        self.proc.stdin.flush()
        ready, _, _ = select.select([self.proc.stdout], [], [], TIMEOUT)
        assert ready, f"{script.name} ran past {TIMEOUT} s"
        code = int(self.proc.stdout.readline())
        out, err = ((cwd / name).read_text(encoding="utf-8") for name in (".stdout", ".stderr"))
        return subprocess.CompletedProcess([str(script)], code, out, err)


#: Seconds an example may take.
TIMEOUT = 300


@pytest.fixture(scope="module")
def _run():
    env = {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-W", "error", str(Path(__file__).with_name("_example_runner.py"))],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, text=True,
    )  # fmt: skip
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready", "the example runner did not start"
        yield _Runner(proc)
    finally:
        assert proc.stdin is not None
        proc.stdin.close()
        proc.wait(timeout=30)


def test_there_are_examples():
    names = [name for name, _ in examples()]
    assert any(n.startswith("README.md") for n in names)
    assert len(names) >= 3 and len(SCRIPTS) >= 4


@pytest.mark.parametrize(("name", "code"), examples(), ids=[name for name, _ in examples()])
def test_documented_example_runs_as_a_script(name, code, tmp_path, _run):
    script = tmp_path / "example.py"
    script.write_text(code, encoding="utf-8")
    proc = _run(script, tmp_path)
    assert proc.returncode == 0, f"{name}:\n{proc.stderr[-2000:]}"


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.name for s in SCRIPTS])
def test_example_script_runs(script, tmp_path, _run):
    text = script.read_text(encoding="utf-8")
    assert 'if __name__ == "__main__":' in text, "examples run their work under the main guard"
    proc = _run(script, tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip(), "an example says what it found"
    # what it says it wrote is there
    for name in re.findall(r"wrote (.+)", proc.stdout):
        for path in name.split(", "):
            assert (tmp_path / path.strip()).stat().st_size > 0
