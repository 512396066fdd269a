"""Standard output is part of the result: closed, full, read-only or broken stdout is never a silent success.

The states of fd 1 are real (``>&-``, ``/dev/full``, a pipe whose reader has
gone), so every case runs ``saltation`` in a subprocess. One interpreter runs
many command paths in turn (text, ``--json``, help, version, a refused option),
pointing fd 1 at each target between runs, to keep the start-up cost to a few
processes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")

SALTATION = [sys.executable, "-m", "saltation"]
ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


def _run(argv: list[str], *, stdout: int | None, shell_redirect: str = "") -> subprocess.CompletedProcess:
    if shell_redirect:
        # The shell applies the redirection, so the interpreter starts with fd 1 as the user left it.
        command = ["sh", "-c", f'"$@" {shell_redirect}', "sh", *SALTATION, *argv]
        return subprocess.run(command, capture_output=False, stderr=subprocess.PIPE, env=ENV, timeout=60)
    return subprocess.run(
        [*SALTATION, *argv], stdout=stdout, stderr=subprocess.PIPE, env=ENV, timeout=60, close_fds=True
    )


def _one_line(stderr: bytes) -> str:
    text = stderr.decode()
    assert "Traceback" not in text, text
    lines = text.splitlines()
    assert len(lines) == 1, text
    return lines[0]


def test_closed_stdout_is_refused_before_any_work():
    result = _run(["linear", "--J", "4.7"], stdout=None, shell_redirect=">&-")
    assert result.returncode == 1
    assert "standard output is closed" in _one_line(result.stderr)


def test_full_stdout_is_a_failed_write():
    with open("/dev/full", "wb") as full:
        result = _run(["linear", "--J", "4.7"], stdout=full.fileno())
    assert result.returncode == 1
    assert _one_line(result.stderr) == "saltation: error: cannot write standard output: No space left on device"


def test_broken_pipe_is_quiet_with_the_sigpipe_status():
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before the first write: every write is EPIPE
    try:
        result = _run(["linear", "--J", "4.7", "--json"], stdout=write_end)
    finally:
        os.close(write_end)
    assert result.returncode == 141
    assert result.stderr == b""


#: Run inside one interpreter: each (label, target, argv) with fd 1 pointed at the target.
DRIVER = textwrap.dedent(
    """
    import json, os, sys, tempfile
    from saltation.cli import main

    cases = json.loads(sys.argv[1])
    results = []
    for label, target, argv in cases:
        if target == "pipe":
            r, w = os.pipe()
            os.close(r)
            fd = w
        elif target == "read-only":
            fd = os.open(os.devnull, os.O_RDONLY)
        else:
            fd = os.open(target, os.O_WRONLY)
        os.dup2(fd, 1)
        os.close(fd)
        err = tempfile.TemporaryFile()
        saved = os.dup(2)
        os.dup2(err.fileno(), 2)
        try:
            status = main(argv)
        except BaseException as exc:  # a case that escapes main is a failure the test reports
            status = repr(exc)
        sys.stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)
        err.seek(0)
        results.append([label, status, err.read().decode()])
    with open(os.environ["STREAMS_RESULTS"], "w") as out:
        json.dump(results, out)
    """
)

#: Every kind of command path: text, --json, a listing, help, version, a refused option.
PATHS = [
    ["linear", "--J", "4.7"],
    ["linear", "--J", "4.7", "--json"],
    ["theory", "--J", "4.7", "--json"],
    ["laws"],
    ["--help"],
    ["linear", "--help"],
    ["--version"],
]


def test_every_command_path_reports_a_stdout_that_fails(tmp_path):
    cases = []
    for argv in PATHS:
        cases += [[f"full {argv}", "/dev/full", argv], [f"read-only {argv}", "read-only", argv]]
        cases += [[f"pipe {argv}", "pipe", argv], [f"null {argv}", os.devnull, argv]]
    # Bad input keeps its own status and line, whatever stdout is.
    cases.append(["bad input, full", "/dev/full", ["linear", "--J", "-1"]])
    results_file = tmp_path / "results.json"
    env = {**ENV, "STREAMS_RESULTS": str(results_file)}
    done = subprocess.run([sys.executable, "-c", DRIVER, json.dumps(cases)], env=env, capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    assert "Traceback" not in done.stderr.decode()
    results = {label: (status, stderr) for label, status, stderr in json.loads(results_file.read_text())}
    assert len(results) == len(cases)
    for argv in PATHS:
        status, stderr = results[f"full {argv}"]
        assert (status, stderr) == (1, "saltation: error: cannot write standard output: No space left on device\n")
        status, stderr = results[f"read-only {argv}"]
        assert (status, stderr) == (1, "saltation: error: cannot write standard output: Bad file descriptor\n")
        assert results[f"pipe {argv}"] == (141, "")
        assert results[f"null {argv}"] == (0, "")
    status, stderr = results["bad input, full"]
    assert status == 2
    assert stderr.startswith("saltation: error: Invalid value for '--J'") and stderr.count("\n") == 1


def test_json_on_stdout_is_whole_when_stdout_works():
    result = _run(["linear", "--J", "4.7", "--json"], stdout=subprocess.PIPE)
    assert result.returncode == 0
    assert result.stderr == b""
    assert json.loads(result.stdout)["J"] == pytest.approx(4.7)
