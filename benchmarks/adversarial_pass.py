"""An adversarial pass over the command line and the public API, beyond the bad-input catalogue.

Each try runs in a fresh process in its own empty folder, with a time limit, and is classified:

* ``traceback``: a Python traceback reached the user (stderr);
* ``hang``: the try ran past its time limit;
* ``unreadable``: a failing command printed other than one line on stderr, or a line over 400
  characters;
* ``unexpected``: the exit status is not the one the try expects (0 answer, 1 numerical failure,
  2 bad input; ``clean`` accepts any of them);
* ``wrong``: the try's own check of the answer (an invariant, a second method, a file left as it
  was) failed;
* ``loss``: a file of the user's was changed or removed;
* ``ok``: none of these.

Usage::

    .venv/bin/python benchmarks/adversarial_pass.py [--jobs 2] [--only SUBSTRING] [--json FILE]

It is not part of the test suite (it takes minutes); the cases it found wrong went into
``tests/test_hostile_inputs.py`` and the tests of the pieces they concern.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SALTATION = str(BIN / "saltation")
PYTHON = sys.executable


@dataclass
class Try:
    """One try: a command (argv, or a shell line with ``shell=True``), what it should give, a check."""

    name: str
    argv: list[str] | str
    expect: str = "ok"  # ok (0) | fail (1) | refuse (2) | clean (0, 1 or 2) | code:N
    limit: float = 60.0
    shell: bool = False
    setup: Callable[[Path], None] | None = None
    check: Callable[[Path, subprocess.CompletedProcess], str | None] | None = None
    env: dict[str, str] = field(default_factory=dict)
    keep: tuple[str, ...] = ()  # files of the user's (made by setup) that must be unchanged
    fragment: str = ""  # a text the one stderr line must hold (refusals)


def cli(*args: str) -> list[str]:
    return [SALTATION, *args]


def api(code: str) -> list[str]:
    """A Python snippet run in a fresh interpreter, with ``st`` the package."""
    prelude = "import numpy as np\nimport saltation as st\n"
    return [PYTHON, "-c", prelude + textwrap.dedent(code)]


def write(name: str, text: str | bytes) -> Callable[[Path], None]:
    def setup(folder: Path) -> None:
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)

    return setup


def chain(*setups: Callable[[Path], None]) -> Callable[[Path], None]:
    def setup(folder: Path) -> None:
        for s in setups:
            s(folder)

    return setup


def stdout_json(check: Callable[[dict], str | None]) -> Callable[[Path, subprocess.CompletedProcess], str | None]:
    def inner(_folder: Path, proc: subprocess.CompletedProcess) -> str | None:
        try:
            data = json.loads(proc.stdout)
        except ValueError as exc:
            return f"stdout is not JSON: {exc}"
        return check(data)

    return inner


def files_exist(*names: str) -> Callable[[Path, subprocess.CompletedProcess], str | None]:
    def inner(folder: Path, _proc: subprocess.CompletedProcess) -> str | None:
        missing = [n for n in names if not (folder / n).exists()]
        return f"missing {missing}" if missing else None

    return inner


def nothing_written(folder: Path, _proc: subprocess.CompletedProcess) -> str | None:
    extra = [p.name for p in folder.iterdir() if not p.name.startswith("user")]
    return f"wrote {extra}" if extra else None


# ---------------------------------------------------------------- plug-ins on PYTHONPATH
def plugin(module_code: str, law_name: str = "broken") -> Callable[[Path], None]:
    """A distribution ``brokenlaw`` with one law entry point, importable from ``folder/site``."""

    def setup(folder: Path) -> None:
        site = folder / "site"
        (site / "brokenlaw-0.1.dist-info").mkdir(parents=True)
        (site / "brokenlaw-0.1.dist-info" / "METADATA").write_text(
            "Metadata-Version: 2.1\nName: brokenlaw\nVersion: 0.1\n"
        )
        (site / "brokenlaw-0.1.dist-info" / "entry_points.txt").write_text(
            f"[saltation.laws]\n{law_name} = brokenlaw_mod:Law\n"
        )
        (site / "brokenlaw_mod.py").write_text(textwrap.dedent(module_code))

    return setup


LAW_TEMPLATE = """
from dataclasses import dataclass
from typing import ClassVar
import numpy as np
from saltation.models import LandingCoefficients, SaltationLaw

@dataclass(frozen=True)
class Law(SaltationLaw):
    name: ClassVar[str] = "{name}"
    label: ClassVar[str] = "a broken test law"
    equation: ClassVar[str] = "x = xi + 1 + h(xi), broken"
    parameters: ClassVar = {{}}
    implements: ClassVar = frozenset()

    def landing_points(self, xi, h_xi, profile, guess=None):
        return {body}

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)
"""


def law_plugin(body: str, name: str = "broken") -> Callable[[Path], None]:
    return plugin(LAW_TEMPLATE.format(name=name, body=body), name)


PLUGIN_ENV = {"PYTHONPATH": "site"}

S = ["simulate", "--J", "4.7"]
T = ["travelling", "--J", "4.7", "--k", "4.49"]
L = ["lattice", "--size", "64", "--L0", "10", "--b", "2", "--q", "0.1", "--D", "0.8", "--steps", "10"]
QUIET_NOISE = ["--no-progress"]


def _a1_close(reference: float, rtol: float) -> Callable[[dict], str | None]:
    def check(data: dict) -> str | None:
        a1 = data.get("a1") or data.get("diagnostics", {}).get("a1")
        if a1 is None:
            return f"no a1 in {sorted(data)[:8]}"
        return None if abs(a1 - reference) <= rtol * abs(reference) else f"a1 {a1} vs {reference}"

    return check


#: What an API try does with the error it expects: one line on stderr (checked), exit status 2.
REPORT = (
    "    assert chr(10) not in str(e)\n"
    "    import sys\n"
    "    print(type(e).__name__ + ': ' + str(e), file=sys.stderr)\n"
    "    raise SystemExit(2)\n"
)


def _tries() -> list[Try]:
    t: list[Try] = []
    add = t.append
    # ------------------------------------------------------------ start, help, version, laws
    for argv in (["--version"], ["-h"], ["laws"], ["laws", "--json"], ["simulate", "--size", "1", "1", "--help"]):
        add(Try("start " + " ".join(argv), cli(*argv), limit=20))
    for command in ("linear", "theory", "eckhaus", "branch", "drift", "lattice", "reproduce", "eckhaus-test"):
        add(Try(f"help {command}", cli(command, "--help"), limit=20))
    add(Try("laws under LC_ALL=C", cli("laws"), env={"LC_ALL": "C", "PYTHONUTF8": "0"}))
    add(Try("no HOME", cli("linear", "--J", "4.7"), env={"HOME": "/nonexistent"}))
    add(Try("TMPDIR missing", cli("linear", "--J", "4.7", "--json"), env={"TMPDIR": "/nonexistent"}))
    add(Try("warnings as errors", cli("linear", "--J", "4.7"), env={"PYTHONWARNINGS": "error"}))
    add(Try("COLUMNS=10", cli("linear", "--help"), env={"COLUMNS": "10"}))
    add(Try("stdin closed", f"{SALTATION} linear --J 4.7 <&-", shell=True))
    # ------------------------------------------------------------ linear, theory, eckhaus
    add(Try("linear just above onset", cli("linear", "--J", "4.6034", "--json")))
    add(
        Try(
            "linear below onset",
            cli("linear", "--J", "4.6", "--json"),
            check=stdout_json(lambda d: None if not d.get("bands") else f"bands below onset {d.get('bands')}"),
        )
    )
    add(Try("linear J at its top", cli("linear", "--J", "10000")))
    add(Try("linear tiny J", cli("linear", "--J", "1e-300")))
    add(Try("linear J with underscores", cli("linear", "--J", "4_7")))
    add(Try("linear J hex", cli("linear", "--J", "0x10"), expect="refuse"))
    add(Try("linear J with spaces", cli("linear", "--J", " 4.7 ")))
    add(Try("linear J empty", cli("linear", "--J", ""), expect="refuse"))
    add(Try("linear J twice", cli("linear", "--J", "4.7", "--J", "4.8")))
    add(Try("linear shadowing 90", cli("linear", "--law", "shadowing", "--param", "impact_angle=90", "--J", "6")))
    add(Try("linear shadowing at 5", cli("linear", "--law", "shadowing", "--param", "impact_angle=5", "--J", "6")))
    add(
        Try(
            "linear shadowing below 5",
            cli("linear", "--law", "shadowing", "--param", "impact_angle=4.99"),
            expect="refuse",
        )
    )
    add(Try("linear gamma spread 2", cli("linear", "--law", "gamma-hops", "--param", "spread=2", "--J", "6")))
    add(Try("linear biased creep -10", cli("linear", "--law", "biased-creep", "--param", "bias=-10", "--J", "6")))
    add(
        Try(
            "linear slope creep 1",
            cli("linear", "--law", "critical-slope-creep", "--param", "inverse_critical_slope=1", "--J", "6"),
        )
    )
    add(
        Try(
            "linear param twice",
            cli("linear", *["--law", "slope-ejection"], "--param", "alpha=1", "--param", "alpha=2"),
        )
    )
    add(Try("linear param on symmetric", cli("linear", "--model", "symmetric", "--param", "alpha=1"), expect="refuse"))
    add(Try("linear plot", cli("linear", "--J", "4.7", "--plot", "d.png"), check=files_exist("d.png")))
    add(Try("linear plot upper-case suffix", cli("linear", "--plot", "d.PNG"), check=files_exist("d.PNG")))
    add(Try("linear plot in missing folder", cli("linear", "--plot", "no/d.png"), expect="refuse"))
    add(
        Try(
            "linear plot on a folder",
            cli("linear", "--plot", "user.png"),
            expect="refuse",
            setup=lambda f: (f / "user.png").mkdir(),
        )
    )
    add(
        Try(
            "linear plot over a user's text",
            cli("linear", "--plot", "user.png"),
            expect="refuse",
            setup=write("user.png", "my notes"),
            keep=("user.png",),
        )
    )
    add(
        Try(
            "linear plot over a user's text, --overwrite",
            cli("linear", "--plot", "user.png", "--overwrite"),
            setup=write("user.png", "my notes"),
        )
    )
    add(Try("linear plot long name", cli("linear", "--plot", "x" * 300 + ".png"), expect="refuse"))
    add(Try("linear plot in /proc", cli("linear", "--plot", "/proc/x.png"), expect="refuse"))
    add(Try("linear plot non-UTF-8 name", f"{SALTATION} linear --plot $'\\xff.png'", shell=True, expect="clean"))
    add(
        Try(
            "linear plot ü under C locale",
            cli("linear", "--plot", "ü.png"),
            expect="clean",
            env={"LC_ALL": "C", "PYTHONUTF8": "0"},
        )
    )
    add(Try("linear to /dev/full", f"{SALTATION} linear --J 4.7 > /dev/full", shell=True, expect="fail"))
    add(Try("linear with stdout closed", f"{SALTATION} linear --J 4.7 >&-", shell=True, expect="fail"))
    add(Try("linear json to /dev/full", f"{SALTATION} linear --J 4.7 --json > /dev/full", shell=True, expect="fail"))
    add(
        Try(
            "linear into a closed pipe",
            f"{SALTATION} laws | head -c 1 > /dev/null; exit ${{PIPESTATUS[0]}}",
            shell=True,
            expect="code:0,141",
        )
    )
    add(Try("theory at k_c", cli("theory", "--J", "4.61", "--json")))
    add(Try("theory far k", cli("theory", "--J", "4.7", "--k", "100"), expect="clean"))
    add(Try("theory symmetric", cli("theory", "--model", "symmetric", "--J", "4.7", "--k", "4.49")))
    add(Try("theory slope ejection", cli("theory", "--law", "slope-ejection", "--param", "alpha=0.5", "--J", "5")))
    add(Try("eckhaus NO", cli("eckhaus", "--J", "4.7", "--json")))
    add(Try("eckhaus symmetric just above onset", cli("eckhaus", "--model", "symmetric", "--J", "4.6034")))
    add(
        Try(
            "eckhaus gamma hops",
            cli("eckhaus", "--law", "gamma-hops", "--param", "spread=0.5", "--J", "5"),
            expect="clean",
        )
    )
    add(Try("eckhaus without J", cli("eckhaus")))
    # ------------------------------------------------------------ simulate (1D)
    add(Try("simulate short", cli(*S, "--t-end", "1")))
    add(Try("simulate below onset", cli("simulate", "--J", "4.5", "--json"), expect="clean"))
    add(Try("simulate outside the band", cli(*S, "--k", "10", "--json"), expect="clean"))
    add(Try("simulate two wavelengths", cli(*S, "--wavelengths", "2", "--t-end", "5")))
    add(Try("simulate noise", cli(*S, "--init", "noise", "--seed", "3", "--t-end", "2")))
    add(Try("simulate zero amplitude", cli(*S, "--amplitude", "0", "--t-end", "2"), expect="clean"))
    add(Try("simulate tiny amplitude", cli(*S, "--amplitude", "1e-300", "--t-end", "2"), expect="clean"))
    add(Try("simulate paper scheme", cli(*S, "--method", "paper", "--t-end", "0.5", "--sites", "64")))
    add(
        Try(
            "simulate out twice",
            f"{SALTATION} simulate --J 4.7 --t-end 1 --out a.nc && {SALTATION} simulate --J 4.7 --t-end 1 --out a.nc",
            shell=True,
        )
    )
    add(
        Try(
            "simulate over a branch file",
            f"{SALTATION} branch --J 4.7 --n-points 3 --no-stability --out a.nc && "
            f"{SALTATION} simulate --J 4.7 --t-end 1 --out a.nc",
            shell=True,
            expect="refuse",
        )
    )
    add(Try("simulate plot as nc", cli(*S, "--plot", "a.nc"), expect="refuse"))
    add(
        Try(
            "simulate out plot gif",
            cli(*S, "--t-end", "1", "--out", "x.nc", "--plot", "x.png", "--animate", "x.gif"),
            check=files_exist("x.nc", "x.png", "x.gif"),
        )
    )
    add(Try("simulate mp4", cli(*S, "--t-end", "1", "--animate", "x.mp4"), expect="clean"))
    add(Try("simulate physical", cli(*S, "--t-end", "1", "--physical", "fine_sand", "--out", "p.nc")))
    add(Try("simulate physical unknown", cli(*S, "--physical", "gravel", "--out", "p.nc"), expect="refuse"))
    add(Try("simulate physical without out", cli(*S, "--t-end", "1", "--physical", "fine_sand"), expect="clean"))
    add(Try("simulate two snapshots", cli(*S, "--t-end", "1", "--snapshots", "2", "--out", "s.nc")))
    add(Try("simulate tiny t_end", cli(*S, "--t-end", "1e-9", "--json"), expect="clean"))
    add(Try("simulate small dt_max", cli(*S, "--t-end", "0.01", "--dt-max", "1e-6")))
    add(Try("simulate tight tol", cli(*S, "--tol", "1e-13", "--json"), expect="clean"))
    add(Try("simulate tight steady tol", cli(*S, "--steady-tol", "1e-15", "--t-end", "50"), expect="clean"))
    add(
        Try(
            "simulate slope ejection edge",
            cli("simulate", "--law", "slope-ejection", "--param", "alpha=4", "--J", "6", "--t-end", "2"),
            expect="clean",
        )
    )
    add(
        Try(
            "simulate shadowing low angle",
            cli("simulate", "--law", "shadowing", "--param", "impact_angle=45", "--J", "6", "--t-end", "2"),
            expect="clean",
        )
    )
    add(
        Try(
            "simulate gamma hops",
            cli("simulate", "--law", "gamma-hops", "--param", "spread=1", "--J", "6", "--t-end", "2"),
            expect="clean",
        )
    )
    add(
        Try(
            "simulate slope creep 1",
            cli(
                "simulate",
                "--law",
                "critical-slope-creep",
                "--param",
                "inverse_critical_slope=1",
                "--J",
                "6",
                "--t-end",
                "2",
            ),
            expect="clean",
        )
    )
    add(Try("simulate 2D", cli(*S, "--size", "8", "8", "--t-end", "1")))
    add(
        Try(
            "simulate 2D below onset",
            cli("simulate", "--J", "4.0", "--size", "8", "8", "--t-end", "2", "--json"),
            expect="clean",
            check=stdout_json(
                lambda d: (
                    None
                    if d.get("phase_velocity") in (None, "none")
                    else f"flat 2D bed prints v = {d.get('phase_velocity')}"
                )
            ),
        )
    )
    add(
        Try(
            "simulate 2D out",
            cli(*S, "--size", "8", "8", "--t-end", "1", "--out", "p.nc", "--plot", "p.png"),
            check=files_exist("p.nc", "p.png"),
        )
    )
    add(Try("simulate json and out", cli(*S, "--t-end", "1", "--json", "--out", "j.nc")))
    add(Try("simulate seed with sine", cli(*S, "--t-end", "1", "--seed", "5"), expect="clean"))
    add(
        Try(
            "simulate into a file-folder",
            cli(*S, "--out", "user/x.nc"),
            expect="refuse",
            setup=write("user", "a file"),
            keep=("user",),
        )
    )
    add(Try("simulate out folder path", cli(*S, "--out", "./"), expect="refuse"))
    add(
        Try(
            "simulate out symlink to a user's file",
            cli(*S, "--t-end", "1", "--out", "x.nc"),
            expect="refuse",
            setup=lambda f: (write("user.txt", "victim")(f), (f / "x.nc").symlink_to("user.txt")),
            keep=("user.txt",),
        )
    )
    add(Try("simulate out FIFO", cli(*S, "--out", "x.nc"), expect="refuse", setup=lambda f: os.mkfifo(f / "x.nc")))
    add(Try("simulate 4 modes", cli(*S, "--modes", "4", "--t-end", "1"), expect="clean"))
    add(Try("simulate max 8 modes", cli(*S, "--max-modes", "8"), expect="clean"))
    add(Try("simulate many wavelengths", cli(*S, "--wavelengths", "64", "--t-end", "1")))
    add(Try("simulate far above onset", cli("simulate", "--J", "5000", "--t-end", "0.1"), expect="clean", limit=300))
    add(Try("simulate J 30", cli("simulate", "--J", "30", "--t-end", "1"), expect="clean"))
    add(Try("simulate tiny k", cli(*S, "--k", "1e-6", "--t-end", "1"), expect="clean"))
    add(
        Try(
            "simulate snapshots do not move the answer",
            f"{SALTATION} simulate --J 4.7 --k 4.49 --t-end 5 --json > a.json && "
            f"{SALTATION} simulate --J 4.7 --k 4.49 --t-end 5 --snapshots 10 --json > b.json",
            shell=True,
            check=lambda f, _p: _same_a1(f / "a.json", f / "b.json", 1e-12),
        )
    )
    add(
        Try(
            "simulate against travelling",
            f"{SALTATION} simulate --J 4.7 --k 4.49 --json > a.json && "
            f"{SALTATION} travelling --J 4.7 --k 4.49 --json > b.json",
            shell=True,
            check=lambda f, _p: _same_a1(f / "a.json", f / "b.json", 1e-6),
        )
    )
    add(
        Try(
            "simulate SIGINT",
            cli(*S, "--wavelengths", "128", "--init", "noise", "--t-end", "1e4", "--out", "x.nc", "--no-progress"),
            expect="code:130",
            limit=30,
            check=_readable_or_absent("x.nc"),
        )
    )
    add(
        Try(
            "simulate SIGTERM",
            cli(*S, "--wavelengths", "128", "--init", "noise", "--t-end", "1e4", "--out", "x.nc"),
            expect="code:143",
            limit=30,
            check=_readable_or_absent("x.nc"),
        )
    )
    add(
        Try(
            "reproduce SIGTERM",
            cli("reproduce", "--quick", "--sections", "paper", "--no-progress", "--out", "r"),
            expect="code:143",
            limit=30,
        )
    )
    # ------------------------------------------------------------ travelling, branch, stability, drift
    add(Try("travelling", cli(*T, "--json")))
    add(Try("travelling band edge", cli("travelling", "--J", "4.7", "--k", "4.3"), expect="clean"))
    add(Try("travelling outside band", cli("travelling", "--J", "4.7", "--k", "4.7"), expect="clean"))
    add(Try("travelling below onset", cli("travelling", "--J", "4.6", "--k", "4.49"), expect="clean"))
    add(Try("travelling far above onset", cli("travelling", "--J", "30", "--k", "3.28"), expect="clean", limit=150))
    add(Try("travelling far above onset 2", cli("travelling", "--J", "30", "--k", "4.0"), expect="clean", limit=150))
    add(
        Try(
            "travelling symmetric h+c",
            f"{SALTATION} travelling --model symmetric --J 4.7 --k 4.49 --json > a.json"
            f" && {SALTATION} travelling --model symmetric --J 4.7 --k 4.49 --mean-height 3 --json > b.json",
            shell=True,
            check=lambda f, _p: _same_a1(f / "a.json", f / "b.json", 1e-8),
        )
    )
    add(Try("travelling out physical", cli(*T, "--out", "t.nc", "--physical", "fine_sand"), check=files_exist("t.nc")))
    add(
        Try(
            "travelling shadowing",
            cli("travelling", "--law", "shadowing", "--param", "impact_angle=60", "--J", "6", "--k", "4.5"),
            expect="clean",
        )
    )
    add(Try("branch short", cli("branch", "--J", "4.7", "--n-points", "5")))
    add(
        Try(
            "branch in J",
            cli("branch", "--J", "4.7", "--vary", "J", "--range", "4.7", "4.9", "--k", "4.49", "--n-points", "5"),
            expect="clean",
        )
    )
    add(Try("branch outside band", cli("branch", "--J", "4.7", "--range", "4.0", "5.0"), expect="clean"))
    add(Try("branch vary nope", cli("branch", "--J", "4.7", "--vary", "nope"), expect="refuse"))
    add(Try("branch json", cli("branch", "--J", "4.7", "--no-stability", "--json", "--n-points", "4")))
    add(
        Try(
            "branch out plot",
            cli("branch", "--J", "4.7", "--n-points", "4", "--out", "b.nc", "--plot", "b.png"),
            check=files_exist("b.nc", "b.png"),
        )
    )
    add(
        Try(
            "branch shadowing angle",
            cli(
                "branch",
                "--law",
                "shadowing",
                "--vary",
                "impact_angle",
                "--range",
                "90",
                "80",
                "--J",
                "6",
                "--n-points",
                "5",
            ),
            expect="clean",
        )
    )
    add(Try("stability", cli("stability", "--J", "4.7", "--k", "4.49")))
    add(Try("stability transverse", cli("stability", "--J", "4.7", "--k", "4.49", "--transverse")))
    add(Try("stability outside band", cli("stability", "--J", "4.7", "--k", "4.7"), expect="clean"))
    add(Try("stability many mu", cli("stability", "--J", "4.7", "--k", "4.49", "--n-mu", "4096"), expect="clean"))
    add(
        Try(
            "drift short",
            cli(
                "drift",
                "--law",
                "slope-ejection",
                "--vary",
                "alpha",
                "--range",
                "0",
                "0.1",
                "--J",
                "4.8",
                "--points",
                "3",
                "--no-check",
                "--no-eckhaus",
            ),
        )
    )
    add(
        Try(
            "drift no law parameter",
            cli("drift", "--law", "no", "--vary", "x", "--range", "0", "1", "--J", "4.8"),
            expect="refuse",
        )
    )
    add(
        Try(
            "drift physical",
            cli(
                "drift",
                "--law",
                "slope-ejection",
                "--vary",
                "alpha",
                "--range",
                "0",
                "0.1",
                "--J",
                "4.8",
                "--points",
                "3",
                "--no-check",
                "--no-eckhaus",
                "--physical",
                "fine_sand",
            ),
        )
    )
    add(
        Try(
            "drift out plot",
            cli(
                "drift",
                "--law",
                "slope-ejection",
                "--vary",
                "alpha",
                "--range",
                "0",
                "0.1",
                "--J",
                "4.8",
                "--points",
                "3",
                "--no-check",
                "--no-eckhaus",
                "--out",
                "d.nc",
                "--plot",
                "d.png",
            ),
            check=files_exist("d.nc", "d.png"),
        )
    )
    # ------------------------------------------------------------ lattice
    add(Try("lattice", cli(*L)))
    add(Try("lattice 2D", cli(*L[:2], "32", "32", *L[3:])))
    add(Try("lattice D 0", cli(*L[:-4], "--D", "0", "--steps", "10")))
    add(Try("lattice D 1", cli(*L[:-4], "--D", "1", "--steps", "10")))
    add(Try("lattice b 0", cli(*L[:6], "0", *L[7:])))
    add(
        Try(
            "lattice L0 over the size",
            cli("lattice", "--size", "16", "--L0", "100", "--b", "2", "--q", "0.1", "--D", "0.8", "--steps", "10"),
            expect="clean",
        )
    )
    add(Try("lattice many threads", cli(*L[:2], "32", "32", *L[3:], "--threads", "4096"), expect="clean"))
    add(
        Try(
            "lattice files",
            cli(*L, "--out", "l.nc", "--plot", "l.png", "--animate", "l.gif"),
            check=files_exist("l.nc", "l.png", "l.gif"),
        )
    )
    add(Try("lattice sequential", cli(*L, "--update", "sequential")))
    add(Try("lattice big q", cli(*L[:8], "1000", *L[9:]), expect="clean"))
    # ------------------------------------------------------------ long beds
    add(
        Try(
            "eckhaus-test short",
            cli("eckhaus-test", "--law", "no", "--J", "4.7", "--k", "4.45", "--wavelengths", "8", "--t-end", "10"),
        )
    )
    add(
        Try(
            "eckhaus-test far above onset",
            cli("eckhaus-test", "--law", "no", "--J", "50", "--k", "4.5", "--wavelengths", "16", "--t-end", "50"),
            expect="clean",
        )
    )
    add(
        Try(
            "eckhaus-test band edge",
            cli("eckhaus-test", "--law", "no", "--J", "4.7", "--k", "4.33", "--wavelengths", "8", "--t-end", "5"),
            expect="clean",
        )
    )
    add(
        Try(
            "selection small",
            cli(
                "wavelength-selection",
                "--law",
                "no",
                "--seeds",
                "1",
                "--wavelengths",
                "8",
                "--t-end",
                "20",
                "--no-lattice",
            ),
            expect="clean",
            limit=120,
        )
    )
    add(
        Try(
            "selection workers 1000",
            cli(
                "wavelength-selection",
                "--law",
                "no",
                "--seeds",
                "1",
                "--wavelengths",
                "8",
                "--t-end",
                "5",
                "--no-lattice",
                "--workers",
                "1000",
            ),
            expect="clean",
        )
    )
    # ------------------------------------------------------------ reproduce: the user's folder
    R = ("reproduce", "--quick", "--sections", "paper", "--no-progress")
    add(
        Try(
            "reproduce out is a file",
            cli(*R, "--out", "user"),
            expect="refuse",
            setup=write("user", "x"),
            keep=("user",),
        )
    )
    add(
        Try(
            "reproduce over a user's report",
            cli(*R, "--out", "r"),
            expect="refuse",
            setup=write("r/report.md", "my notes"),
            keep=("r/report.md",),
            fragment="report.md",
        )
    )
    add(
        Try(
            "reproduce over a user's notes",
            cli(*R, "--out", "r"),
            expect="refuse",
            setup=write("r/notes.txt", "mine"),
            keep=("r/notes.txt",),
        )
    )
    add(
        Try(
            "reproduce keeps a user's temporary",
            cli(*R, "--out", "r"),
            expect="refuse",
            setup=write("r/.data.backup01.tmp", "keep"),
            keep=("r/.data.backup01.tmp",),
        )
    )
    add(
        Try(
            "reproduce lock symlink",
            cli(*R, "--out", "r"),
            expect="clean",
            setup=lambda f: (
                write("user.txt", "victim")(f),
                (f / "r").mkdir(),
                (f / "r" / ".saltation.lock").symlink_to("../user.txt"),
            ),
            keep=("user.txt",),
        )
    )
    add(
        Try(
            "reproduce unreachable scheduler",
            cli(*R, "--out", "r", "--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "1"),
            expect="clean",
            limit=20,
        )
    )
    add(
        Try(
            "reproduce scheduler http",
            cli(*R, "--out", "r", "--scheduler", "http://127.0.0.1:1"),
            expect="clean",
            limit=20,
        )
    )
    add(
        Try(
            "reproduce scheduler is a web server",
            f"{PYTHON} -m http.server 18799 --bind 127.0.0.1 >/dev/null 2>&1 & s=$!; sleep 1; "
            f"{SALTATION} reproduce --quick --sections paper --no-progress --out r --scheduler tcp://127.0.0.1:18799"
            " --scheduler-timeout 2; c=$?; kill $s; exit $c",
            shell=True,
            expect="clean",
            limit=20,
        )
    )
    add(Try("reproduce paper missing", cli(*R, "--out", "r", "--paper", "none.tex"), expect="refuse"))
    add(
        Try(
            "reproduce paper empty",
            cli(*R, "--out", "r", "--paper", "user.tex"),
            expect="refuse",
            setup=write("user.tex", ""),
        )
    )
    add(
        Try(
            "reproduce paper binary",
            cli(*R, "--out", "r", "--paper", "user.tex"),
            expect="refuse",
            setup=write("user.tex", bytes(range(256)) * 4),
        )
    )
    add(
        Try(
            "reproduce paper huge number",
            cli(*R, "--out", "r", "--paper", "user.tex"),
            expect="refuse",
            setup=write("user.tex", "\\begin{equation} a = 10^{400} \\end{equation}"),
            limit=20,
        )
    )
    add(
        Try(
            "reproduce paper long sum",
            cli(*R, "--out", "r", "--paper", "user.tex"),
            expect="refuse",
            setup=write("user.tex", "\\begin{equation} a = " + " + ".join(["1"] * 200000) + "\\end{equation}"),
            limit=20,
        )
    )
    add(
        Try(
            "reproduce twice at once",
            f"{SALTATION} reproduce --quick --sections paper --no-progress --out r 2>first.err & p=$!; sleep 4; "
            f"{SALTATION} reproduce --quick --sections paper --no-progress --out r; c=$?; kill -TERM $p; wait $p; "
            "exit $c",
            shell=True,
            expect="refuse",
            limit=30,
        )
    )
    # ------------------------------------------------------------ the API
    M = "m = st.NishimoriOuchi(4.7)\n"
    for label, code, expect in (
        ("growth_rate float32", M + "print(st.growth_rate(m, np.float32(4.5)))", "ok"),
        ("growth_rate array", M + "print(st.growth_rate(m, np.array([4.5, 4.6])))", "ok"),
        ("growth_rate complex k", M + "st.growth_rate(m, 4.5 + 0j)", "TypeError"),
        ("growth_rate str k", M + "st.growth_rate(m, '4.5')", "TypeError"),
        ("growth_rate bool k", M + "st.growth_rate(m, True)", "TypeError"),
        ("growth_rate nan ky", M + "st.growth_rate(m, 4.5, ky=float('nan'))", "ValueError"),
        ("get_model upper case", "st.get_model('NO', 4.7)", "any"),
        ("get_model numpy J", "print(st.get_model('no', np.int64(5)))", "ok"),
        ("get_model bool J", "st.get_model('no', True)", "TypeError"),
        ("critical_point by name", "print(st.critical_point('symmetric'))", "ok"),
        ("unstable_bands huge k_max", M + "st.unstable_bands(m, k_max=1e7)", "ValueError"),
        (
            "simulate bool wavelengths",
            M + "from saltation.simulation import simulate\nsimulate(m, 4.5, wavelengths=True)",
            "TypeError",
        ),
        (
            "travelling flat guess",
            M + "from saltation.travelling import travelling_ripple\n"
            "r = travelling_ripple(m, 4.5, guess=(np.zeros(17), 0.0))\nassert not (r.success and r.a1 < 1e-8), r",
            "any",
        ),
        (
            "bloch huge n_mu",
            M + "from saltation.travelling import travelling_ripple, bloch_stability\n"
            "bloch_stability(travelling_ripple(m, 4.5), n_mu=10**7)",
            "ValueError",
        ),
        (
            "eckhaus_boundary far above onset",
            "from saltation.travelling import eckhaus_boundary\n"
            "r = eckhaus_boundary(st.get_model('no', 30), max_time=10)\nprint(r.status, r.message)",
            "any",
        ),
        ("check_law by name", "from saltation.models import check_law\ncheck_law('no')", "any"),
        (
            "check_law huge n_modes",
            "from saltation.models import check_law\ncheck_law(st.get_law('slope-ejection', 4.8), n_modes=10**6)",
            "ValueError",
        ),
        (
            "continue_branch huge max_step",
            M + "from saltation.travelling import continue_branch\n"
            "b = continue_branch(m, max_step=1e9, n_modes=16)\nprint(b.status)",
            "any",
        ),
        (
            "to_physical foreign dataset",
            "import xarray as xr\nfrom saltation.io import to_physical\n"
            "to_physical(xr.Dataset({'h': ('x', np.zeros(3))}), 'fine_sand')",
            "ValueError",
        ),
        ("series unknown", "from saltation.weakly_nonlinear import series\nseries('nope')", "ValueError"),
        (
            "ripple_prediction dict",
            M + "from saltation.weakly_nonlinear import ripple_prediction\nprint(ripple_prediction(m, 4.5).to_dict())",
            "ok",
        ),
        ("NishimoriOuchi nan", "st.NishimoriOuchi(float('nan'))", "ValueError"),
        ("NishimoriOuchi bool", "st.NishimoriOuchi(True)", "TypeError"),
        ("shadowing at its edge", "print(st.get_law('shadowing', 6, impact_angle=5))", "ok"),
        ("shadowing past its edge", "st.get_law('shadowing', 6, impact_angle=4)", "ValueError"),
        (
            "planform small",
            M + "from saltation.planform import simulate_planform\n"
            "print(simulate_planform(m, (10, 10), (8, 8), t_end=1).status)",
            "any",
        ),
        (
            "lattice numpy size",
            "from saltation.lattice import run_lattice\n"
            "print(run_lattice(np.int64(64), L0=10, b=2, q=0.1, D=0.8, steps=5).status)",
            "any",
        ),
        (
            "simulate negative wavelengths",
            M + "from saltation.simulation import simulate\nsimulate(m, 4.5, wavelengths=-1)",
            "ValueError",
        ),
        (
            "eckhaus_rederived",
            "from saltation.weakly_nonlinear import eckhaus_rederived\nprint(eckhaus_rederived('no'))",
            "ok",
        ),
    ):
        if expect in ("TypeError", "ValueError"):
            code = f"try:\n{textwrap.indent(code, '    ')}\nexcept {expect} as e:\n{REPORT}raise SystemExit(0)"
            add(Try(f"api {label}", api(code), expect="refuse"))
        else:
            code = f"try:\n{textwrap.indent(code, '    ')}\nexcept (TypeError, ValueError) as e:\n{REPORT}"
            # The first ripple far above onset is one solve (about a minute); max_time is checked between ripples.
            limit = 150.0 if "far above onset" in label else 60.0
            add(Try(f"api {label}", api(code), expect="ok" if expect == "ok" else "clean", limit=limit))
    # ------------------------------------------------------------ plug-ins
    add(
        Try(
            "plugin sys.exit: linear",
            cli("linear", "--J", "4.7"),
            setup=plugin("import sys\nsys.exit(3)\n"),
            env=PLUGIN_ENV,
        )
    )
    add(
        Try(
            "plugin sys.exit: simulate help",
            cli("simulate", "--help"),
            setup=plugin("import sys\nsys.exit(3)\n"),
            env=PLUGIN_ENV,
        )
    )
    add(
        Try(
            "plugin sys.exit: laws",
            cli("laws"),
            setup=plugin("import sys\nsys.exit(3)\n"),
            env=PLUGIN_ENV,
            expect="clean",
        )
    )
    add(
        Try(
            "plugin import error: laws",
            cli("laws"),
            setup=plugin("import no_such_module\n"),
            env=PLUGIN_ENV,
            expect="clean",
        )
    )
    add(
        Try(
            "plugin wrong shape: linear",
            cli("linear", "--law", "broken", "--J", "4.7"),
            env=PLUGIN_ENV,
            setup=law_plugin("xi[:-1] + 1"),
            expect="clean",
            fragment="broken",
        )
    )
    add(
        Try(
            "plugin wrong shape: simulate",
            cli("simulate", "--law", "broken", "--J", "4.7", "--t-end", "1"),
            env=PLUGIN_ENV,
            setup=law_plugin("xi[:-1] + 1"),
            expect="clean",
            fragment="broken",
        )
    )
    add(
        Try(
            "plugin NaN: simulate",
            cli("simulate", "--law", "broken", "--J", "4.7", "--t-end", "1"),
            env=PLUGIN_ENV,
            setup=law_plugin("xi + np.nan"),
            expect="clean",
            fragment="broken",
        )
    )
    add(
        Try(
            "plugin complex: linear",
            cli("linear", "--law", "broken", "--J", "4.7"),
            env=PLUGIN_ENV,
            setup=law_plugin("xi + 1 + h_xi + 1e-3j * h_xi"),
            expect="clean",
            fragment="broken",
        )
    )
    add(
        Try(
            "plugin other laws unharmed",
            cli("linear", "--law", "shadowing", "--J", "6"),
            env=PLUGIN_ENV,
            setup=law_plugin("xi + np.nan"),
        )
    )
    return t


def _same_a1(a: Path, b: Path, rtol: float) -> str | None:
    try:
        da, db = json.loads(a.read_text()), json.loads(b.read_text())
    except (OSError, ValueError) as exc:
        return f"unreadable output: {exc}"

    def a1(d: dict) -> float | None:
        return d.get("a1") if "a1" in d else d.get("diagnostics", {}).get("a1")

    x, y = a1(da), a1(db)
    if x is None or y is None:
        return f"no a1 ({x}, {y})"
    return None if abs(x - y) <= rtol * max(abs(x), abs(y)) else f"a1 {x!r} against {y!r}"


SIGNAL_TRIES = {
    "simulate SIGINT": signal.SIGINT,
    "simulate SIGTERM": signal.SIGTERM,
    "reproduce SIGTERM": signal.SIGTERM,
}


def _readable_or_absent(name: str) -> Callable[[Path, subprocess.CompletedProcess], str | None]:
    """A file written after an interrupt must be whole (it holds the data up to then) or absent."""

    def inner(folder: Path, _proc: subprocess.CompletedProcess) -> str | None:
        path = folder / name
        if not path.exists():
            return None
        import h5py

        try:
            with h5py.File(path, "r") as f:
                return None if f.attrs.get("saltation_file_kind") is not None else "no file kind"
        except OSError as exc:
            return f"{name} unreadable: {exc}"

    return inner


def run_try(tr: Try) -> dict:
    folder = Path(tempfile.mkdtemp(prefix="adv-"))
    try:
        if tr.setup:
            tr.setup(folder)
        before = {n: (folder / n).read_bytes() for n in tr.keep}
        env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
        env.update({k: (str(folder / v) if k == "PYTHONPATH" else v) for k, v in tr.env.items()})
        start = time.perf_counter()
        kind = "ok"
        detail = ""
        try:
            if tr.name in SIGNAL_TRIES:
                proc_ = subprocess.Popen(
                    tr.argv, cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
                )
                time.sleep(3.0)
                proc_.send_signal(SIGNAL_TRIES[tr.name])
                out, err = proc_.communicate(timeout=tr.limit)
                proc = subprocess.CompletedProcess(tr.argv, proc_.returncode, out, err)
            else:
                proc = subprocess.run(
                    tr.argv,
                    cwd=folder,
                    env=env,
                    capture_output=True,
                    text=True,
                    timeout=tr.limit,
                    shell=tr.shell,
                    executable="/bin/bash" if tr.shell else None,
                    errors="replace",
                )
        except subprocess.TimeoutExpired:
            return {"name": tr.name, "kind": "hang", "detail": f"past {tr.limit} s", "seconds": tr.limit}
        elapsed = time.perf_counter() - start
        err_lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
        codes = {"ok": {0}, "fail": {1}, "refuse": {2}, "clean": {0, 1, 2}}
        wanted = {int(c) for c in tr.expect[5:].split(",")} if tr.expect.startswith("code:") else codes[tr.expect]
        if "Traceback" in proc.stderr:
            kind, detail = "traceback", proc.stderr.strip().splitlines()[-1][:300]
        elif proc.returncode not in wanted:
            kind, detail = "unexpected", f"exit {proc.returncode}: {' | '.join(err_lines)[:300]}"
        elif proc.returncode not in (0, 141) and (
            len(err_lines) not in (1, 2 if proc.returncode >= 128 else 1) or len(err_lines[0]) > 400
        ):
            kind, detail = "unreadable", f"{len(err_lines)} lines: {' | '.join(err_lines)[:300]}"
        elif tr.fragment and not any(tr.fragment in ln for ln in err_lines):
            kind, detail = "unreadable", f"no {tr.fragment!r} in {' | '.join(err_lines)[:300]}"
        else:
            changed = [
                n for n, data in before.items() if not (folder / n).exists() or (folder / n).read_bytes() != data
            ]
            if changed:
                kind, detail = "loss", f"changed {changed}"
            elif tr.check is not None:
                problem = tr.check(folder, proc)
                if problem:
                    kind, detail = "wrong", problem
        if kind == "ok":
            detail = (err_lines[-1] if err_lines else "")[:200]
        return {"name": tr.name, "kind": kind, "detail": detail, "exit": proc.returncode, "seconds": round(elapsed, 2)}
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", default="")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    tries = [tr for tr in _tries() if args.only in tr.name]
    results = []
    with cf.ThreadPoolExecutor(args.jobs) as pool:
        for res in pool.map(run_try, tries):
            results.append(res)
            mark = "  " if res["kind"] == "ok" else "!!"
            print(f"{mark} {res['kind']:<10} {res.get('seconds', 0):6.1f}s  {res['name']}: {res['detail']}", flush=True)
    counts: dict[str, int] = {}
    for res in results:
        counts[res["kind"]] = counts.get(res["kind"], 0) + 1
    print(f"{len(results)} tries: " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())))
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0 if counts.get("ok", 0) == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
