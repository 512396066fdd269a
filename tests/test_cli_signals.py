"""SIGTERM and SIGHUP end a command as Ctrl-C does: what was computed is written, exit 128 + signal."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import h5py
import pytest

ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
#: A run of about half a minute: the signal lands in the middle of it.
LONG_RUN = ["simulate", "--J", "4.7", "--wavelengths", "128", "--init", "noise", "--t-end", "1e4"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_a_stop_signal_mid_run_writes_the_run_and_exits_128_plus_its_number(tmp_path, sig):
    proc = subprocess.Popen(
        [sys.executable, "-m", "saltation.cli", *LONG_RUN, "--out", "x.nc", "--progress", "--json"],
        cwd=tmp_path,
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        seen = b""
        while seen.count(b"\r") < 4:  # the progress bar has moved: the time loop runs
            byte = proc.stderr.read(1)
            assert byte, "the run ended before the signal"
            seen += byte
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    text = err.decode()
    assert proc.returncode == 128 + int(sig), text
    assert "Traceback" not in text
    assert text.strip().splitlines()[-1].strip().startswith("saltation: interrupted; what was computed up to then")
    result = json.loads(out)
    assert result["status"].lower() == "interrupted" and 0 < result["t_end"] < 1e4
    with h5py.File(tmp_path / "x.nc", "r") as f:  # whole, and holding the run up to the signal
        assert f.attrs["saltation_file_kind"] in ("simulate", b"simulate")
        assert f["time"].shape[0] >= 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.nc"]


def test_a_child_process_that_inherits_the_handler_takes_the_default_action():
    """The handler raises only in the process that installed it; a fork ends by the signal itself."""
    code = (
        "import os, signal, sys, time\n"
        "from saltation.cli import _stop_signals_interrupt\n"
        "with _stop_signals_interrupt([]):\n"
        "    pid = os.fork()\n"
        "    if pid == 0:\n"
        "        time.sleep(30); os._exit(0)\n"
        "    time.sleep(0.5)  # past the fork: CPython drops a signal that arrives during it\n"
        "    os.kill(pid, signal.SIGTERM)\n"
        "    _, status = os.waitpid(pid, 0)\n"
        "    sys.exit(0 if os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGTERM else 1)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True, timeout=60)
    assert done.returncode == 0, done.stderr.decode()
