"""Hostile input catalogue: every option of every command, and the public entry points, get a clear answer.

Each CLI case is ``(argv, exit status, fragment of the one stderr line)``: the
command runs in-process, prints exactly one line on stderr (no traceback), exits
with the status (2 bad input, 1 numerical failure, 0 with a warning) and writes
nothing in its working folder. Each API case is ``(callable, args, kwargs,
exception type, fragment)``. Sizes that cannot fit in any machine's memory
(1e9 modes need ~1e21 bytes with a dense Newton solve) are refused by the
memory estimate before any allocation, whatever the machine.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import xarray as xr

import saltation as st
from saltation import linear as lin
from saltation._status import Outcome
from saltation.cli import main
from saltation.dynamics import eckhaus_test
from saltation.io import to_physical
from saltation.lattice import run_lattice
from saltation.limits import (
    DOMAINS,
    EXPANSION_EPS_MAX,
    TOL_MIN,
    InsufficientMemoryError,
    available_memory,
    spectral_memory,
    travelling_memory,
)
from saltation.planform import simulate_planform
from saltation.simulation import Output, PaperOptions, Resolution, simulate
from saltation.travelling import continue_branch, eckhaus_boundary, travelling_ripple
from saltation.weakly_nonlinear import eckhaus_rederived, ripple_prediction

#: Longest any one case may take (s).
CASE_SECONDS = 10.0
BIG = "1000000000"  # 1e9: modes, sites or cells that fit in no memory

S = ["simulate", "--J", "4.7"]
SP = [*S, "--method", "paper"]
P = [*S, "--size", "10", "10"]
T = ["travelling", "--J", "4.7", "--k", "4.49"]
B = ["branch", "--J", "4.7"]
ST = ["stability", "--J", "4.7", "--k", "4.49"]
L = ["lattice", "--size", "64", "--L0", "10", "--b", "2", "--q", "0.1", "--D", "0.8", "--steps", "10"]
D = ["drift", "--law", "slope-ejection", "--vary", "alpha", "--range", "0", "0.1", "--J", "4.8"]
E = ["eckhaus-test", "--law", "no", "--J", "4.7", "--k", "4.45"]
LAW = ["--law", "slope-ejection"]

#: Float options by command base; each gets NaN, +-inf and an absurd magnitude.
FLOAT_OPTIONS: list[tuple[list[str], str, str]] = [
    # (base, option, a value outside its domain)
    (["linear"], "--J", "1e308"),
    (["theory"], "--J", "1e5"),
    (["theory", "--J", "4.7"], "--k", "1e300"),
    (["eckhaus"], "--J", "-4.7"),
    (S, "--J", "0"),
    (S, "--k", "-1"),
    (S, "--tol", "1e-300"),
    (S, "--dt-max", "1e300"),
    (S, "--rtol", "1"),
    (S, "--nufft-eps", "0.01"),
    (S, "--amplitude", "1e3"),
    (S, "--t-end", "-5"),
    (S, "--steady-tol", "2"),
    (SP, "--dt-factor", "1"),
    (P, "--J", "1e7"),
    (P, "--k", "0"),
    (P, "--amplitude", "-1"),
    (P, "--t-end", "1e300"),
    (P, "--sample-interval", "0"),
    (P, "--rtol", "5"),
    (T, "--J", "-1"),
    (T, "--k", "1e9"),
    (T, "--tol", "0"),
    (T, "--mean-height", "1e300"),
    (B, "--J", "1e300"),
    (B, "--tol", "1e-20"),
    (ST, "--J", "0"),
    (ST, "--k", "-4.49"),
    (ST, "--tol", "1"),
    (L, "--L0", "1e300"),
    (L, "--b", "1e300"),
    (L, "--q", "1e300"),
    (L, "--amplitude", "1e300"),
    (D, "--J", "1e5"),
    (D, "--k", "-1"),
    (E[:5], "--k", "1e300"),
    (E, "--J", "1e5"),
    (E, "--t-end", "1e300"),
    (E, "--sample-interval", "0"),
    (["reproduce", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler-timeout", "1e5"),
]

CATALOGUE: list[tuple[list[str], int, str]] = []
for _base, _option, _outside in FLOAT_OPTIONS:
    CATALOGUE += [
        ([*_base, _option, "nan"], 2, f"'{_option}': must be finite"),
        ([*_base, _option, "inf"], 2, f"'{_option}': must be finite"),
        ([*_base, _option, "-inf"], 2, f"'{_option}': must be finite"),
        ([*_base, _option, _outside], 2, f"'{_option}': must lie in"),
    ]
# Two-number float options: each number is checked.
for _argv in (
    [*P[:3], "--size", "10", "inf"],
    [*P[:3], "--size", "10", "nan"],
    [*P[:3], "--size", "-1", "10"],
    [*P[:3], "--size", "1e7", "10"],
    [*P[:3], "--size", "0", "10"],
):
    CATALOGUE.append((_argv, 2, "'--size': must"))
CATALOGUE += [
    ([*B, "--k-range", "nan", "4.5"], 2, "'--k-range': must be finite"),
    ([*B, "--k-range", "4.4", "inf"], 2, "'--k-range': must be finite"),
    ([*B, "--k-range", "-1", "4.5"], 2, "'--k-range': must lie in"),
    ([*D[:6], "nan", "0.1", *D[8:]], 2, "'--range': must be finite"),
    ([*D[:6], "0", "inf", *D[8:]], 2, "'--range': must be finite"),
    ([*L[:4], "nan", *L[5:]], 2, "'--L0': must be finite"),
    ([*L, "--D", "nan"], 2, "'--D': must be finite"),
    ([*L, "--D", "inf"], 2, "'--D': must be finite"),
    ([*P, "--snapshot", "nan"], 2, "'--snapshot': must be finite"),
]

# Integers: out of their range, not integers, absurd.
CATALOGUE += [
    ([*S, "--wavelengths", "0"], 2, "'--wavelengths': must be an integer in [1"),
    ([*S, "--wavelengths", "-3"], 2, "'--wavelengths'"),
    ([*S, "--wavelengths", "2.5"], 2, "is not a valid integer"),
    ([*S, "--modes", "2"], 2, "'--modes': 2 is not in the range"),
    ([*S, "--modes", "nan"], 2, "is not a valid integer"),
    ([*S, "--max-modes", "1"], 2, "'--max-modes'"),
    ([*SP, "--sites", "4"], 2, "'--sites'"),
    ([*S, "--snapshots", "1"], 2, "--snapshots"),
    ([*S, "--snapshots", BIG], 2, "--snapshots"),
    ([*S, "--seed", "-1"], 2, "seed must be an integer >= 0"),
    ([*S, "--seed", "x"], 2, "is not a valid integer"),
    ([*P, "--modes", "3", "4"], 2, "modes[0] must be an integer >= 4"),
    ([*P, "--modes", "8", "1"], 2, "'--modes': must be an integer in [2"),
    ([*P, "--modes", "8"], 2, "'--modes' requires 2 arguments"),
    ([*P, "--threads", "0"], 2, "'--threads': must be an integer in [1, 4096]"),
    ([*P, "--threads", "-1"], 2, "'--threads'"),
    ([*P, "--seed", "-2"], 2, "seed must be an integer >= 0"),
    ([*T, "--modes", "2"], 2, "'--modes'"),
    ([*T, "--max-modes", "0"], 2, "'--max-modes'"),
    ([*B, "--n-points", "1"], 2, "'--n-points': must be an integer in [2, 100000]"),
    ([*B, "--n-points", BIG], 2, "'--n-points'"),
    ([*B, "--modes", "-4"], 2, "'--modes'"),
    ([*ST, "--n-mu", "0"], 2, "'--n-mu': must be an integer in [1, 4096]"),
    ([*ST, "--n-mu", "-3"], 2, "'--n-mu'"),
    ([*ST, "--n-mu", BIG], 2, "'--n-mu'"),
    ([*ST, "--modes", "1"], 2, "'--modes'"),
    ([*L[:2], "0", *L[3:]], 2, "'--size': must be an integer in [1"),
    ([*L, "--size", "64", "0"], 2, "'--size': must be an integer in [1"),
    ([*L[:2], "-5", *L[3:]], 2, "'--size': must be an integer in [1"),
    ([*L, "--steps", "0"], 2, "'--steps': must be an integer in [1"),
    ([*L, "--steps", "-1"], 2, "'--steps'"),
    ([*L, "--samples", "0"], 2, "'--samples'"),
    ([*L, "--snapshots", "1"], 2, "'--snapshots'"),
    ([*L, "--threads", "0"], 2, "'--threads'"),
    ([*L, "--seed", "-1"], 2, "seed must be an integer >= 0"),
    (["lattice", "--size", "64", "64", "64", *L[3:]], 2, "--size takes one or two numbers"),
    ([*D, "--points", "1"], 2, "'--points'"),
    ([*D, "--points", BIG], 2, "'--points'"),
    ([*D, "--modes", "2"], 2, "'--modes'"),
    (["reproduce", "--workers", "0"], 2, "'--workers'"),
    (["reproduce", "--sections", "nope"], 2, "--sections must be names among paper,"),
    (["reproduce", "--sections", ""], 2, "--sections must be names among"),
    (["reproduce", "--sections", "paper,,field"], 2, "--sections must be names among"),
    ([*D, "--no-check", "--points", "1"], 2, "'--points'"),
]

# Memory: sizes that fit in no machine are refused before any work, naming the option.
CATALOGUE += [
    ([*S, "--modes", BIG], 2, "--modes 1000000000: the spectral simulation"),
    ([*S, "--wavelengths", BIG], 2, "--wavelengths 1000000000: the spectral simulation"),
    ([*S, "--max-modes", "1000000000000"], 2, "--max-modes 1000000000000: the spectral simulation"),
    ([*SP, "--sites", BIG, "--t-end", "1"], 2, "--sites 1000000000: the paper's scheme"),
    ([*P, "--modes", "100000", "100000"], 2, "--modes 100000 100000: the 2D run needs"),
    ([*T, "--modes", BIG], 2, "--modes 1000000000: the error estimate's solve needs"),
    ([*T, "--max-modes", "1000000000000"], 2, "--max-modes 1000000000000: the travelling-ripple solver"),
    ([*B, "--modes", BIG], 2, "--modes 1000000000"),
    ([*ST, "--modes", BIG], 2, "--modes 1000000000"),
    ([*L[:2], BIG, *L[3:]], 2, "--size 1000000000: the lattice needs"),
    (["lattice", "--size", "100000", "100000", *L[3:]], 2, "--size 100000 100000: the lattice needs"),
    ([*D, "--modes", BIG], 2, "--modes 1000000000: the travelling-ripple solver"),
]

# Contradictions, empty ranges, validity of the weakly nonlinear expansion.
CATALOGUE += [
    ([*S, "--modes", "64", "--max-modes", "16"], 2, "--modes 64 forces the resolution and --max-modes 16"),
    ([*S, "--modes", "16", "--max-modes", "64"], 2, "give one"),
    ([*SP, "--max-modes", "64"], 2, "--max-modes caps the adaptive spectral resolution"),
    ([*S, "--sites", "64"], 2, "--sites applies to the other method"),
    ([*S, "--dt-factor", "0.1"], 2, "--dt-factor applies to the other method"),
    ([*SP, "--dt-max", "0.1"], 2, "--dt-max applies to the other method"),
    ([*SP, "--rtol", "1e-6"], 2, "--rtol applies to the other method"),
    ([*SP, "--nufft-eps", "1e-9"], 2, "--nufft-eps applies to the other method"),
    ([*T, "--modes", "16", "--max-modes", "64"], 2, "give one"),
    ([*ST, "--modes", "16", "--max-modes", "64"], 2, "give one"),
    ([*B, "--modes", "16", "--max-modes", "64"], 2, "give one"),
    ([*B, "--k-range", "4.5", "4.5"], 2, "--k-range: must span an interval"),
    ([*D[:6], "0.1", "0.1", *D[8:]], 2, "range must have two different ends"),
    (["theory", "--k", "4.5"], 2, "--k needs --J"),
    (["eckhaus", "--J", "1e3"], 2, "outside the range of the weakly nonlinear expansion"),
    (["eckhaus", "--J", "6"], 2, "eps = sqrt((J - J_c)/J_c) = 0.551 exceeds 0.5"),
    (["eckhaus", "--model", "symmetric", "--J", "100"], 2, "outside the range"),
    (["eckhaus", "--J", "4.0"], 2, "J must exceed J_c"),
    (["theory", "--J", "100"], 0, "warning: J = 100 is outside the range of the weakly nonlinear expansion"),
    (["theory", "--J", "100", "--json"], 0, "warning: J = 100 is outside the range"),
    ([*P, "--snapshot", "200"], 2, "snapshot_times must lie in [0, t_end = 100]"),
    ([*P, "--snapshot", "-1"], 2, "snapshot_times must be finite and >= 0"),
]

# Laws and their parameters, names and choices, output paths, unknown options.
CATALOGUE += [
    (["linear", "--model", "dune"], 2, "'dune' is not one of"),
    (["linear", "--law", "nope"], 2, "'nope' is not one of"),
    (["linear", "--param", "alpha=1"], 2, "'alpha' is not a parameter of the 'no' law"),
    (["linear", *LAW, "--param", "alpha=nan"], 2, "alpha must be finite"),
    (["linear", *LAW, "--param", "alpha=inf"], 2, "alpha must be finite"),
    (["linear", *LAW, "--param", "alpha=1e9"], 2, "alpha must lie in [-4, 4]"),
    (["linear", *LAW, "--param", "alpha"], 2, "expected KEY=VALUE"),
    (["linear", *LAW, "--param", "alpha=x"], 2, "alpha must be a number"),
    (["linear", *LAW, "--param", "=1"], 2, "expected KEY=VALUE"),
    (["linear", "--model", "no", "--law", "symmetric"], 2, "disagree; give one"),
    (["theory", *LAW, "--param", "alpha=-1e300"], 2, "alpha must lie in"),
    ([*S, *LAW, "--param", "beta=1"], 2, "'beta' is not a parameter"),
    ([*T, "--law", "shadowing", "--param", "impact_angle=1e9"], 2, "impact_angle must lie in"),
    (["drift", "--law", "slope-ejection", "--vary", "nope", "--range", "0", "0.1", "--J", "4.8"], 2, "vary must be"),
    ([*D[:6], "0", "1e300", *D[8:]], 2, "alpha must lie in [-4, 4]"),
    (["linear", "--J", "abc"], 2, "'abc' is not a valid float"),
    (["linear", "--plot", "x.gif"], 2, "--plot must end in one of .png, .pdf, .svg"),
    (["linear", "--plot", ""], 2, "--plot must name a file"),
    ([*S, "--out", "x.txt"], 2, "--out must end in one of .nc"),
    ([*S, "--plot", "x.gif"], 2, "--plot must end in one of"),
    ([*S, "--animate", "x.png"], 2, "--animate"),
    ([*S, "--method", "euler"], 2, "'euler' is not one of"),
    ([*S, "--init", "square"], 2, "'square' is not one of"),
    ([*P, "--init", "square"], 2, "'square' is not one of"),
    ([*P, "--out", "x.txt"], 2, "--out must end in one of .nc"),
    ([*T, "--out", "x.txt"], 2, "--out"),
    ([*B, "--out", "x.png"], 2, "--out must end in one of .nc"),
    ([*B, "--plot", "x.nc"], 2, "--plot must end in one of"),
    ([*L, "--jump", "leap"], 2, "'leap' is not one of"),
    ([*L, "--update", "random"], 2, "'random' is not one of"),
    ([*L, "--out", "x.txt"], 2, "--out must end in one of .nc"),
    ([*L, "--b", "-1"], 2, "'--b': must lie in [0, 1e+06]"),
    ([*L, "--q", "0"], 2, "'--q': must lie in (0, 1000]"),
    ([*L, "--D", "2"], 2, "D must be in [0, 1]"),
    ([*D, "--plot", "x.gif"], 2, "--plot must end in one of"),
    ([*E, "--noise", "nan"], 2, "'--noise': must be finite"),
    ([*E, "--noise", "-1"], 2, "'--noise': -1.0 is not in the range"),
    ([*E, "--settle", "inf"], 2, "'--settle': must be finite"),
    ([*E, "--settle", "-1"], 2, "'--settle': -1.0 is not in the range"),
    ([*E, "--wavelengths", "3"], 2, "'--wavelengths': 3 is not in the range"),
    ([*E, "--seed", "-1"], 2, "'--seed': -1 is not in the range"),
    ([*E, "--modes-per-wavelength", "2"], 2, "'--modes-per-wavelength': 2 is not in the range"),
    ([*E, "--out", "x.txt"], 2, "--out must end in one of .nc"),
    ([*E, "--plot", "x.gif"], 2, "--plot must end in one of"),
    ([*E, "--param", "alpha=1"], 2, "'alpha' is not a parameter of the 'no' law"),
    (["eckhaus-test", "--law", "no", "--J", "4.5", "--k", "4.45"], 2, "--J 4.5 is below the onset J_c = 4.60334"),
    ([*E[:5], "--k", "4.9"], 2, "--k 4.9 lies outside the band of growing modes"),
    (["wavelength-selection", "--law", "nope"], 2, "laws must be registered law names"),
    (["wavelength-selection", "--flux-ratio", "0.5"], 2, "'--flux-ratio': 0.5 is not in the range"),
    (["wavelength-selection", "--flux-ratio", "nan"], 2, "'--flux-ratio': must be finite"),
    (["wavelength-selection", "--seeds", "0"], 2, "'--seeds': 0 is not in the range"),
    (["wavelength-selection", "--wavelengths", "2"], 2, "'--wavelengths': 2 is not in the range"),
    (["wavelength-selection", "--t-end", "-1"], 2, "'--t-end': must lie in"),
    (["wavelength-selection", "--workers", "0"], 2, "'--workers': 0 is not in the range"),
    (["simulate"], 2, "Missing option '--J'"),
    (["travelling", "--J", "4.7"], 2, "Missing option '--k'"),
    (["lattice", "--size", "64"], 2, "Missing option"),
    (["drift", "--law", "no"], 2, "Missing option"),
    ([*S, "--no-such-option"], 2, "No such option"),
    (["laws", "--json", "--nope"], 2, "No such option"),
    (["nope"], 2, "No such command 'nope'"),
    (["reproduce", "--out", ""], 2, "--out must name a folder"),
    (["reproduce", "--scheduler", ""], 2, "--scheduler must be a Dask scheduler address"),
]

# Below onset: a bad physical input (exit status 2), refused before the solve.
CATALOGUE += [
    (["travelling", "--J", "4.0", "--k", "4.5"], 2, "--J 4 is below the onset J_c = 4.60334"),
]

# A folder that no file can be created in, whatever its permission bits say (root, /proc); an initial
# amplitude below the round-off of the landing points.
CATALOGUE += [
    ([*S, "--amplitude", "1e-300"], 2, "'--amplitude': must lie in [1e-12, 10]"),
    ([*P, "--amplitude", "1e-13"], 2, "'--amplitude': must lie in [1e-12, 10]"),
    (["linear", "--plot", "/proc/x.png"], 2, "--plot '/proc/x.png': folder '/proc' is not writable"),
    (["reproduce", "--out", "/proc/r"], 2, "--out '/proc/r': folder '/proc' is not writable"),
]

# Streams and bounded dynamics: an Eckhaus test far above onset, its wall and its sizes.
CATALOGUE += [
    (
        ["eckhaus-test", "--law", "no", "--J", "50", "--k", "4.5", "--wavelengths", "16", "--t-end", "50"],
        2,
        "this bed needs --modes-per-wavelength >= 17",
    ),
    ([*E, "--max-time", "0"], 2, "--max-time"),
    ([*E, "--wavelengths", BIG], 2, "--wavelengths 1000000000: the Eckhaus test"),
]

# Law parameters inside their ranges with no finite-wavelength onset: the flat bed stable at every flux
# (slope ejection at alpha = 1, gamma hops of spread >= 1) or a long-wave onset (slope ejection at
# alpha > 1). The commands that need an onset say so in one line; `linear` answers (tests/test_linear_onset.py).
_NO_ONSET = "is stable at every flux J: the real part of its saltation symbol is <= 0"
CATALOGUE += [
    (["theory", "--law", "slope-ejection", "--param", "alpha=1"], 2, _NO_ONSET),
    (["theory", "--J", "6", "--law", "gamma-hops", "--param", "spread=2"], 2, _NO_ONSET),
    (["eckhaus", "--J", "6", "--law", "gamma-hops", "--param", "spread=1"], 2, _NO_ONSET),
    (["travelling", "--J", "6", "--k", "2", "--law", "slope-ejection", "--param", "alpha=1"], 2, _NO_ONSET),
    (["stability", "--J", "6", "--k", "2", "--law", "gamma-hops", "--param", "spread=2"], 2, _NO_ONSET),
    (["branch", "--J", "6", "--law", "gamma-hops", "--param", "spread=1"], 2, _NO_ONSET),
    (["simulate", "--J", "6", "--t-end", "1", "--law", "slope-ejection", "--param", "alpha=1"], 2, _NO_ONSET),
    (["linear", "--law", "slope-ejection", "--param", "alpha=1", "--plot", "d.png"], 2, "no J-k diagram to draw"),
    (["theory", "--J", "6", "--law", "slope-ejection", "--param", "alpha=2"], 2, "is long-wave: the neutral flux"),
    (["eckhaus", "--J", "6", "--law", "slope-ejection", "--param", "alpha=4"], 2, "J_c = 0.333333 as k -> 0"),
    (["branch", "--J", "6", "--law", "slope-ejection", "--param", "alpha=2"], 2, "reaches k = 0 (a long-wave onset)"),
    (["theory", "--law", "gamma-hops", "--param", "spread=0.9"], 2, "stable at every flux J <= 10000"),
]


# A bad physical input (below onset, outside the band of growing modes) exits 2 naming the option,
# its value and the bound, before the ripple's solve (test_no_ripple_is_refused_before_the_solve).
CATALOGUE += [
    (["travelling", "--model", "no", "--J", "4.0", "--k", "4.4"], 2, "--J 4 is below the onset J_c = 4.60334"),
    (["stability", "--model", "symmetric", "--J", "4.5", "--k", "4.5"], 2, "--J 4.5 is below the onset J_c = 4.60334"),
    (["travelling", "--model", "no", "--J", "4.8", "--k", "6"], 2, "--k 6 lies outside the band of growing modes"),
    (["stability", "--model", "no", "--J", "4.8", "--k", "4.1"], 2, "(4.21238, 4.78674) at --J 4.8"),
]


# A bad physical input of the branch commands, the Eckhaus test and the selection table: the ripple at
# the first point of the range (below onset, outside the band of growing modes, outside the law's
# domain) refused in one line naming the option, before any solve (test_branch_start_is_refused_before_the_solve).
_BELOW = "is below the onset J_c = 4.60334"
_SHADOW = ["--law", "shadowing", "--vary", "impact_angle"]
CATALOGUE += [
    (["branch", "--model", "no", "--J", "4.0"], 2, f"--J 4 {_BELOW} of the no law"),
    (["branch", "--model", "no", "--J", "4.8", "--range", "4.0", "4.5"], 2,
     "the start of --range 4 lies outside the band of growing modes (4.21238, 4.78674) at --J 4.8"),
    (["branch", "--model", "no", "--J", "4.8", "--k-range", "4.9", "4.5"], 2,
     "the start of --k-range 4.9 lies outside the band of growing modes (4.21238, 4.78674)"),
    (["branch", "--model", "no", "--vary", "J", "--k", "4.5", "--range", "4.5", "5"], 2,
     f"the start of --range 4.5 {_BELOW}"),
    (["branch", "--model", "no", "--vary", "J", "--k", "6", "--range", "5", "30"], 2,
     "--k 6 lies outside the band of growing modes (4.10462, 4.9063) at the start of --range 5"),
    (["branch", *_SHADOW, "--range", "90", "60", "--J", "4"], 2, f"--J 4 {_BELOW} of the shadowing law at"),
    (["branch", *_SHADOW, "--range", "100", "60", "--J", "6"], 2, "--range 100 60: impact_angle must lie in [5, 90]"),
    (["branch", *_SHADOW, "--range", "90", "60", "--J", "6", "--k", "20"], 2,
     "--k 20 lies outside the band of growing modes (3.83501, 5.22596) at --J 6"),
    (["drift", *_SHADOW, "--range", "90", "60", "--J", "1"], 2, f"--J 1 {_BELOW} of the shadowing law at impact_angle"),
    (["drift", *_SHADOW, "--range", "90", "60", "--J", "6", "--k", "20"], 2,
     "--k 20 lies outside the band of growing modes (3.83501, 5.22596) at --J 6"),
    (["drift", *_SHADOW, "--range", "90", "2", "--J", "6"], 2, "--range 90 2: impact_angle must lie in [5, 90]"),
    (["drift", "--law", "gamma-hops", "--param", "spread=1", "--vary", "spread", "--range", "1", "0.5", "--J", "6"], 2,
     _NO_ONSET),
    (["eckhaus-test", "--law", "no", "--J", "4.0", "--k", "4.5"], 2, f"--J 4 {_BELOW} of the no law"),
    (["eckhaus-test", "--law", "no", "--J", "4.8", "--k", "6"], 2, "--k 6 lies outside the band of growing modes"),
    (["wavelength-selection", "--flux-ratio", "1"], 2, "'--flux-ratio': 1.0 is not in the range x>1.0"),
]  # fmt: skip


def _id(case) -> str:
    return " ".join(case[0])[:80]


@pytest.mark.parametrize(("argv", "code", "fragment"), CATALOGUE, ids=[_id(c) for c in CATALOGUE])
def test_hostile_command_line(tmp_path, monkeypatch, capsys, argv, code, fragment):
    monkeypatch.chdir(tmp_path)  # relative output paths land here: nothing may be written
    start = time.perf_counter()
    got = main(list(argv))
    elapsed = time.perf_counter() - start
    _out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert got == code, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert fragment in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == []
    assert elapsed <= CASE_SECONDS


def test_the_catalogue_covers_every_option_of_every_command():
    """Every option of ``saltation --help`` (and of the 2D simulate) appears in some case."""
    from saltation.cli import app
    from saltation.cli._planform import planform_command

    given = {a for argv, _c, _f in CATALOGUE for a in argv if a.startswith("--")}
    harmless = {"--help", "--version", "--json", "--quiet", "--overwrite", "--progress", "--no-progress"}
    harmless |= {"--no-stability", "--transverse", "--eckhaus", "--no-eckhaus", "--quick", "--no-progress"}
    harmless |= {"--physical", "--paper"}  # presets and the paper's source: their own tests
    harmless |= {"--lattice", "--no-lattice"}  # wavelength-selection's switch: tests/test_dynamics.py
    missing = []
    for command in [*app.commands.values(), planform_command]:
        for param in command.params:
            for opt in getattr(param, "opts", []):
                if opt.startswith("--") and opt not in given and opt not in harmless:
                    missing.append(f"{command.name} {opt}")
    assert not missing, missing
    assert len(CATALOGUE) >= 150


# ------------------------------------------------------------ Python API
NO = st.NishimoriOuchi(4.7)
API_CASES = [
    # model arguments: a law's name (with J where the answer depends on it), else TypeError naming it
    (lin.growth_rate, ("no", 4.5), {}, TypeError, "J is required when model is a law's name"),
    (lin.growth_rate, (3.5, 4.5), {}, TypeError, "model must be a law's name"),
    (lin.growth_rate, (None, 4.5), {}, TypeError, "model must be a law's name"),
    (lin.growth_rate, ("dune", 4.5), {"J": 4.7}, ValueError, "model must be one of"),
    (lin.growth_rate, (NO, float("nan")), {}, ValueError, "k must be finite and > 0"),
    (lin.frequency, ("no", 4.5), {}, TypeError, "J is required"),
    (lin.phase_velocity, ([1], 4.5), {"J": 4.7}, TypeError, "model must be a law's name"),
    (lin.group_velocity, ("no", -1.0), {"J": 4.7}, ValueError, "k must be finite and > 0"),
    (lin.critical_point, (3.5,), {}, TypeError, "model must be a law's name"),
    (lin.critical_point, ("dune",), {}, ValueError, "model must be one of"),
    (lin.unstable_bands, ("no",), {}, TypeError, "J is required"),
    (lin.unstable_bands, (NO,), {"k_max": float("inf")}, ValueError, "k_max must be finite"),
    (lin.linear_stability, (None,), {}, TypeError, "model must be a law's name"),
    (lin.neutral_flux, (3.5, 4.5), {}, TypeError, "model must be a law's name"),
    (st.get_model, (3, 4.7), {}, TypeError, "model must be a law's name"),
    (st.get_model, ("no",), {}, TypeError, "J is required"),
    (st.get_model, ("no", float("nan")), {}, ValueError, "J must be finite"),
    (st.get_model, ("no", 1e308), {}, ValueError, "J must lie in (0, 10000]"),
    (st.get_law, (2.0, 4.7), {}, TypeError, "law must be a law's name"),
    (st.NishimoriOuchi, (1e5,), {}, ValueError, "J must lie in (0, 10000]"),
    (st.Symmetric, (-1.0,), {}, ValueError, "J must lie in"),
    (simulate, ("no", 4.5), {}, TypeError, "model must be a SaltationModel instance"),
    (simulate, (NO, float("nan")), {}, ValueError, "k must be finite"),
    (
        simulate,
        (NO, 4.5),
        {"resolution": Resolution(n_modes=10**9)},
        InsufficientMemoryError,
        "n_modes 1000000000: the spectral simulation",
    ),
    (simulate, (NO, 4.5), {"wavelengths": 10**9}, InsufficientMemoryError, "wavelengths 1000000000"),
    (
        simulate,
        (NO, 4.5),
        {"resolution": Resolution(max_modes=10**12)},
        InsufficientMemoryError,
        "max_modes 1000000000000",
    ),
    (
        simulate,
        (NO, 4.5),
        {"method": "paper", "options": PaperOptions(n_sites=10**9)},
        InsufficientMemoryError,
        "n_sites 1000000000: the paper's scheme",
    ),
    (travelling_ripple, (NO, 4.5), {"n_modes": 10**9}, InsufficientMemoryError, "n_modes 1000000000"),
    (travelling_ripple, (NO, 4.5), {"tol": 1e-300}, ValueError, "tol must lie in [2.22045e-14"),
    (travelling_ripple, (NO, 4.5), {"tol": float("nan")}, ValueError, "tol must be finite"),
    (travelling_ripple, ("no", 4.5), {}, TypeError, "J is required"),
    (travelling_ripple, (3.5, 4.5), {"J": 4.7}, TypeError, "model must be a law's name"),
    (travelling_ripple, (NO, 4.5), {"mean_height": float("inf")}, ValueError, "mean_height must be finite"),
    (ripple_prediction, ("no", 4.5), {}, TypeError, "J is required"),
    (ripple_prediction, (3.5, 4.5), {"J": 4.7}, TypeError, "model must be a law's name"),
    (ripple_prediction, (NO, 0.0), {}, ValueError, "k must be finite and > 0"),
    (simulate_planform, ("no", (10, 10), (16, 8)), {}, TypeError, "model must be a SaltationModel instance"),
    (simulate_planform, (NO, (10, 10), (100_000, 100_000)), {}, InsufficientMemoryError, "modes 100000 100000"),
    (
        run_lattice,
        (10**9,),
        {"L0": 10, "b": 2, "q": 0.1, "D": 0.8, "steps": 1},
        InsufficientMemoryError,
        "size 1000000000: the lattice",
    ),
    (run_lattice, (64,), {"L0": 1e300, "b": 2, "q": 0.1, "D": 0.8, "steps": 1}, ValueError, "L0 must lie in"),
    (run_lattice, (64,), {"L0": 10, "b": 1e300, "q": 0.1, "D": 0.8, "steps": 1}, ValueError, "b must lie in"),
    (continue_branch, (NO,), {"start": 4.5, "stop": 4.5, "n_modes": 12}, ValueError, "start and stop must differ"),
    (continue_branch, (NO,), {"tol": 0.0}, ValueError, "tol must lie in"),
    (eckhaus_boundary, (3.5, 4.7), {}, TypeError, "model must be a law's name"),
]

# Streams and bounded dynamics: to_physical on datasets saltation did not write, the Eckhaus test's band and sizes.
API_CASES += [
    (to_physical, (xr.Dataset({"h": ("x", np.ones(4))}),), {}, ValueError, "ds has no global attribute"),
    (eckhaus_test, ("no", 4.45), {"J": 4.7, "band": (4.53, 4.36)}, ValueError, "k_low < k_high, got (4.53, 4.36)"),
    (eckhaus_test, ("no", 4.5), {"J": 50.0, "wavelengths": 16}, ValueError, "modes_per_wavelength >= 17"),
    (eckhaus_test, ("no", 4.45), {"J": 4.7, "max_time": math.nan}, ValueError, "max_time"),
]

# Bounds of every size and count, and the misleading API answers of the linear theory, travelling
# ripples, continuation and check_law.
from saltation.models import check_law as _check_law  # noqa: E402
from saltation.travelling import drift_reversal as _drift_reversal  # noqa: E402

_DRIFT = ("slope-ejection", "alpha", (0.0, 0.1), 4.8)
API_CASES += [
    (lin.unstable_bands, (NO,), {"k_max": 1e7}, ValueError, "k_max must lie in (0, 1e+06]"),
    (lin.unstable_bands, (NO,), {"scan_points": 10**9}, ValueError, "scan_points must be an integer in [16"),
    (lin.critical_point, ("no",), {"scan_points": 10**9}, ValueError, "scan_points must be an integer in"),
    (lin.growth_rate, (NO, 4.5), {"ky": float("nan")}, ValueError, "ky must be finite"),
    (lin.growth_rate, (NO, True), {}, TypeError, "k must be a real number or an array of them, got True"),
    (lin.growth_rate, (NO, 4.5), {"ky": True}, TypeError, "ky must be a real number"),
    (lin.neutral_flux, ("no", False), {}, TypeError, "k must be a real number"),
    (_check_law, ("no",), {}, TypeError, "J is required when law is a law's name"),
    (_check_law, (3.5,), {}, TypeError, "law must be a law's name, class or a SaltationModel"),
    (_check_law, (NO,), {"n_modes": 10**6}, ValueError, "n_modes must be an integer in [3, 1024]"),
    (_drift_reversal, _DRIFT, {"n_points": 10**6}, ValueError, "n_points must be an integer in [2, 100000]"),
    (travelling_ripple, (NO, 4.5), {"guess": (np.zeros(16), 0.0)}, ValueError, "guess is the flat bed"),
    (travelling_ripple, (NO, 4.5), {"max_iterations": 10**9}, ValueError, "max_iterations must be an integer in"),
    (continue_branch, (NO,), {"n_points": 10**6}, ValueError, "n_points must be an integer in [2, 100000]"),
    (continue_branch, (NO,), {"step": 1.0, "max_step": 0.5}, ValueError, "step must not exceed max_step"),
    (continue_branch, (NO,), {"n_mu": 10**7}, ValueError, "n_mu must be an integer in [3, 4096]"),
    (eckhaus_boundary, (NO,), {"n_scan": 10**6}, ValueError, "n_scan must be an integer in [4, 1000]"),
    (eckhaus_boundary, (NO,), {"max_time": -1.0}, ValueError, "max_time must lie in"),
]

# Plug-in laws whose landing points no solver can use (a NaN, a wrong shape, an imaginary part): refused
# at their first use, in one line naming the law.
import dataclasses  # noqa: E402
from typing import ClassVar  # noqa: E402

from saltation.models import LandingCoefficients as _LandingCoefficients  # noqa: E402
from saltation.models import LawOutputError as _LawOutputError  # noqa: E402
from saltation.models import SaltationLaw as _SaltationLaw  # noqa: E402


@dataclasses.dataclass(frozen=True)
class _NaNLanding(_SaltationLaw):
    name: ClassVar[str] = "test-nan-landing"
    label: ClassVar[str] = "test NaN landing"

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi + np.nan

    def landing_coefficients(self, xi, landing, profile):
        return _LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)


@dataclasses.dataclass(frozen=True)
class _ShortLanding(_NaNLanding):
    name: ClassVar[str] = "test-short-landing"

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi[1:] + 1.0 + h_xi[1:]


@dataclasses.dataclass(frozen=True)
class _ComplexLanding(_NaNLanding):
    name: ClassVar[str] = "test-complex-landing"

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi + 0.1j


API_CASES += [
    (lin.critical_point, (_NaNLanding(J=4.8),), {}, _LawOutputError, "the law 'test-nan-landing'"),
    (travelling_ripple, (_ShortLanding(J=4.8), 4.5), {}, _LawOutputError, "of shape (15,), not (16,)"),
    (simulate, (_ComplexLanding(J=4.8), 4.5), {"t_end": 0.1}, _LawOutputError, "complex landing points"),
]


@pytest.mark.parametrize(
    ("function", "args", "kwargs", "error", "fragment"),
    API_CASES,
    ids=[f"{c[0].__name__}{c[1]!r:.40}{c[2]!r:.40}" for c in API_CASES],
)
def test_hostile_python_call(function, args, kwargs, error, fragment):
    start = time.perf_counter()
    with pytest.raises(error) as info:
        function(*args, **kwargs)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)
    assert time.perf_counter() - start <= CASE_SECONDS


def test_a_law_by_name_with_J_gives_the_instance_answer():
    assert lin.growth_rate("no", 4.5, J=4.7) == lin.growth_rate(NO, 4.5)
    assert lin.unstable_bands("symmetric", J=4.7) == lin.unstable_bands(st.Symmetric(4.7))
    assert ripple_prediction("no", 4.49, J=4.7).a1 == ripple_prediction(NO, 4.49).a1


# ------------------------------------------------------ silently wrong before
def test_an_unreachable_tolerance_is_refused_and_a_missed_one_is_no_success(capsys):
    assert main([*T, "--tol", "1e-300", "--json"]) == 2
    assert "100 eps is round-off" in capsys.readouterr().err
    ripple = travelling_ripple(st.NishimoriOuchi(4.8), 4.5, tol=TOL_MIN, max_modes=64)
    assert ripple.status == Outcome.UNRESOLVED and not ripple.status.success
    d = ripple.to_dict()
    assert d["status"] == "UNRESOLVED" and d["success"] is False and "NOT resolved" in d["message"]


def test_a_decayed_bed_is_reported_flat_with_no_speed(capsys):
    assert main(["simulate", "--model", "no", "--J", "4.0", "--k", "4.5"]) == 0
    out = capsys.readouterr().out
    assert "decayed to the flat bed" in out and "the bed is flat" in out
    assert "phase velocity =" not in out and "nan" not in out
    assert main(["simulate", "--J", "4.0", "--k", "4.5", "--json"]) == 0
    import json

    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "FLAT" and d["phase_velocity"] is None and d["error_estimate"] is None


def test_theory_tells_no_ripple_from_outside_the_expansion(capsys):
    below = ripple_prediction(st.NishimoriOuchi(4.0), 4.5)
    assert below.status.name == "NO_RIPPLE" and below.status.success
    far = ripple_prediction(st.NishimoriOuchi(100.0), 4.49)
    assert far.status.name == "OUTSIDE_EXPANSION" and not far.status.success
    assert far.epsilon > EXPANSION_EPS_MAX and "outside the range" in far.message
    near = ripple_prediction(NO, 4.49)
    assert near.status.name == "EXISTS" and near.epsilon < EXPANSION_EPS_MAX
    assert main(["theory", "--J", "4.0", "--k", "4.5"]) == 0
    captured = capsys.readouterr()
    assert "no ripple" in captured.out and captured.err == ""


def test_weakly_nonlinear_bands_are_never_negative_or_inverted():
    er = eckhaus_rederived("no")
    J_c = lin.critical_point("no").J_c
    for J in np.linspace(J_c, J_c * (1 + EXPANSION_EPS_MAX**2), 9):
        for lo, hi in (er.existence_band(J), er.eckhaus_band(J)):
            assert 0 < lo <= hi
    with pytest.raises(ValueError, match="outside the range of the weakly nonlinear expansion"):
        er.existence_band(1e6)
    with pytest.raises(ValueError, match="outside the range"):
        er.eckhaus_band(J_c * (1 + EXPANSION_EPS_MAX**2) * (1 + 1e-9))


def test_every_float_option_has_a_finite_domain_or_is_checked_finite():
    """The domains are intervals of finite ends (no inf bound lets an absurd value through)."""
    for name, domain in DOMAINS.items():
        assert math.isfinite(domain.low) and math.isfinite(domain.high) and domain.low < domain.high, name
        assert domain.why, name


# ------------------------------------------------------- memory estimates
def test_available_memory_is_read():
    available = available_memory()
    assert available is None or available > 0


def _traced_peak(run) -> int:
    import tracemalloc

    tracemalloc.start()
    try:
        run()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_estimates_bound_the_measured_peak():
    """The estimates lie within [1, 4] times the traced peak at a moderate size (numpy reports to tracemalloc).

    The factors were measured as peak RSS (benchmarks/bench_memory.py): 830-840 B n^2 for
    the Newton solve, 780-850 B per mode for the time loop; the estimates round them up.
    """
    travelling_ripple(NO, 4.49, n_modes=12)  # caches and plans outside the measurement
    n = 96
    peak = _traced_peak(lambda: travelling_ripple(NO, 4.49, n_modes=n))
    assert peak <= travelling_memory(n) <= 4 * peak, (peak, travelling_memory(n))
    n = 2**14
    peak = _traced_peak(
        lambda: simulate(
            NO, 4.49, t_end=0.02, resolution=Resolution(n_modes=n, verify=False), output=Output(max_snapshots=2)
        )
    )
    estimate = spectral_memory(n, snapshots=2, companion=True)  # stopped at t_end: with its time-error companion
    assert peak <= estimate <= 4 * peak, (peak, estimate)


# A bad physical input: the refusal comes before any solve.
@pytest.mark.parametrize("argv", [["travelling", "--model", "no", "--J", "4.0", "--k", "4.4"],
                                  ["stability", "--model", "no", "--J", "4.8", "--k", "6"]])  # fmt: skip
def test_no_ripple_is_refused_before_the_solve(monkeypatch, capsys, argv):
    import saltation.travelling as travelling

    def solve(*args, **kwargs):
        raise AssertionError("the ripple was solved for")

    monkeypatch.setattr(travelling, "travelling_ripple", solve)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("J_c" in err[0] or "band of growing modes" in err[0])


# The branch commands: the refusal of a first point without a ripple comes before the continuation.
_BRANCH_STARTS = [
    ["drift", "--law", "shadowing", "--vary", "impact_angle", "--range", "90", "60", "--J", "6", "--k", "20"],
    ["branch", "--model", "no", "--J", "4.8", "--range", "4.0", "4.5"],
    ["branch", "--model", "no", "--vary", "J", "--k", "4.5", "--range", "4.5", "5"],
]


@pytest.mark.parametrize("argv", _BRANCH_STARTS)
def test_branch_start_is_refused_before_the_solve(monkeypatch, capsys, argv):
    import saltation.travelling as travelling

    def solve(*args, **kwargs):
        raise AssertionError("the branch was continued")

    for name in ("continue_branch", "drift_reversal", "travelling_ripple"):
        monkeypatch.setattr(travelling, name, solve)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("J_c" in err[0] or "band of growing modes" in err[0]), err
