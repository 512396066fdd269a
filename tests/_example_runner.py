"""Runs example scripts, each in its own process, forked from an interpreter that has imported the package.

Started as ``python -W error tests/_example_runner.py``. It imports saltation and the
libraries the examples use once, then reads one JSON request a line from stdin
(``{"script": ..., "cwd": ...}``). For each it forks: the child changes to ``cwd``,
sends its output to ``cwd/.stdout`` and ``cwd/.stderr`` and runs the script as
``python script`` would (``runpy.run_path`` as ``__main__``, ``sys.argv = [script]``),
with the interpreter's warning filters. The parent writes the child's exit status
as one line to stdout.

Why: each example in a fresh interpreter spent more time importing numpy, scipy,
matplotlib, xarray and the package than running (measured 0.9–2.2 s a script of
0.6–4 s). A forked child starts with those modules loaded and nothing else shared:
its globals, figures, working folder and exit are its own. Worker processes that an
example starts (forkserver or spawn) import the script as ``__mp_main__``, as under
``python script``, so an example without ``if __name__ == "__main__":`` still fails.
"""

from __future__ import annotations

import json
import os
import runpy
import sys
import traceback


def _child(script: str, cwd: str) -> int:
    os.chdir(cwd)
    devnull = os.open(os.devnull, os.O_RDONLY)  # the requests stay the parent's
    os.dup2(devnull, 0)
    os.close(devnull)
    for fd, name in ((1, ".stdout"), (2, ".stderr")):
        out = os.open(os.path.join(cwd, name), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, fd)
        os.close(out)
    sys.argv = [script]
    sys.path[0] = os.path.dirname(os.path.abspath(script))  # as `python script` sets it
    code = 0
    try:
        runpy.run_path(script, run_name="__main__")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:  # reported as the interpreter would, then exit 1
        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    return code


def main() -> None:
    import matplotlib.pyplot  # noqa: F401
    import xarray  # noqa: F401

    import saltation.cli

    saltation.cli.load_commands()  # every command's module, and with them every subpackage

    print("ready", flush=True)
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:
            code = 1
            try:
                code = _child(request["script"], request["cwd"])
            finally:
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        print(os.waitstatus_to_exitcode(status), flush=True)


if __name__ == "__main__":
    main()
