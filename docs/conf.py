"""Sphinx configuration of the saltation docs (built by the tests with warnings as errors)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

project = "saltation"
author = "saltation developers"
copyright = "saltation developers, BSD-3-Clause"
try:
    from saltation import __version__ as release
except ImportError:  # pragma: no cover - docs built without the package
    release = "unknown"
version = release

extensions = [
    "myst_nb",  # Markdown pages (MyST) and the executed tutorial notebook
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_click",  # docs/cli.md: every command and option, from the click commands themselves
]
source_suffix = {".md": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "images/*.md"]
myst_enable_extensions = ["dollarmath", "substitution"]
# The numbers the pages quote about results ({{ name }}), computed by docs/quoted_numbers.py; the
# tests compute them again and fail on a stored number the program no longer gives.
myst_substitutions = {
    name: entry["text"] for name, entry in json.loads((HERE / "_numbers.json").read_text(encoding="utf-8")).items()
}
myst_heading_anchors = 3

# The tutorial is executed on every build, and a cell that raises fails the build.
# Nothing is cached: a cached result could hide an error.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 120
nb_execution_show_tb = True

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
# Type hints beside each parameter's description, not in the signature line (they are long).
autodoc_typehints = "description"
autodoc_typehints_format = "short"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False
# "Attributes" sections as fields of the class: the dataclass fields are documented once.
napoleon_use_ivar = True

# Short names in numpy docstrings ("name : str") resolve to several attributes of that name
# across the package; the ambiguity is harmless for the reader, so only that warning is silenced.
suppress_warnings = ["ref.python"]

html_theme = "alabaster"
html_title = f"saltation {release}"
html_static_path: list[str] = []

#: Notebooks whose executed copy (myst-nb writes it beside the output folder) is put in the
#: HTML output for download: ``<outdir>/tutorial.ipynb``, linked from the page.
DOWNLOADABLE_NOTEBOOKS = ("tutorial",)


def _copy_executed_notebooks(app, exception) -> None:
    """Copy each executed notebook of :data:`DOWNLOADABLE_NOTEBOOKS` into the HTML output."""
    import shutil

    if exception is not None or app.builder.format != "html":
        return
    executed = Path(app.outdir).parent / "jupyter_execute"
    for name in DOWNLOADABLE_NOTEBOOKS:
        source = executed / f"{name}.ipynb"
        if not source.is_file():
            raise RuntimeError(f"the executed notebook {source} is missing: was {name}.md executed?")
        shutil.copyfile(source, Path(app.outdir) / f"{name}.ipynb")


def _plain_click_text(app, ctx, lines) -> None:
    """The commands' help is plain text, not reStructuredText: ``*`` and ``|`` are literal there."""
    for i, line in enumerate(lines):
        if not line.lstrip().startswith(".. "):
            lines[i] = line.replace("\\", "\\\\").replace("*", "\\*").replace("|", "\\|")


def _named_click_arguments(app, ctx, lines) -> None:
    """Drop the entry of an argument without a name (``lattice``'s NY, documented with ``--size``)."""
    out, skip = [], False
    for line in lines:
        if line.startswith(".. option::"):
            skip = not line[len(".. option::") :].strip()
        elif line and not line.startswith(" "):
            skip = False
        if not skip:
            out.append(line)
    lines[:] = out


def _remember_python_lookups(app, env) -> None:
    """Keep each lookup of the Python domain's ``find_obj`` for the rest of the build.

    Sphinx resolves each type in a parameter list ("float", "array", ...) that names
    no documented object by a search over every documented name, again for each
    occurrence: about 14,000 such searches over some 2,000 objects, a quarter of
    the build. After reading, the objects no longer change, so a lookup's answer
    is the same every time; it is computed once per set of arguments.
    """
    domain = env.get_domain("py")
    find = type(domain).find_obj
    answers: dict[tuple, list] = {}

    def find_obj(env, modname, classname, name, type, searchmode=0):
        key = (modname, classname, name, type, searchmode, len(domain.objects))
        if key not in answers:
            answers[key] = find(domain, env, modname, classname, name, type, searchmode)
        return list(answers[key])

    domain.find_obj = find_obj


def _defining_comment(module: str, name: str, depth: int = 0) -> list[str] | None:
    """The ``#:`` comment above the assignment of ``name`` in ``module``, following re-exports.

    A lazily loaded package names its public data in ``__init__.pyi``; the value and its
    comment live in a private module (sometimes re-exported once more from the core), where
    autodoc's analyser of the package does not look.
    """
    import ast
    import importlib

    from sphinx.errors import PycodeError
    from sphinx.pycode import ModuleAnalyzer

    if depth > 3:
        return None
    try:
        docs = ModuleAnalyzer.for_module(module).find_attr_docs()
    except PycodeError:  # a module without source: nothing to find
        return None
    if ("", name) in docs:
        return list(docs[("", name)])
    spec = importlib.util.find_spec(module)
    if spec is None or spec.origin is None:
        return None
    source = Path(spec.origin)
    for path in (source.with_suffix(".pyi"), source):
        if not path.is_file():
            continue
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.ImportFrom) and any((a.asname or a.name) == name for a in node.names):
                package = module if source.name.startswith("__init__") else module.rpartition(".")[0]
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                target = f"{base}.{node.module}" if node.level else node.module
                found = _defining_comment(target, name, depth + 1)
                if found:
                    return found
    return None


#: Public data of the lazily loaded packages: "module.name" -> its comment lines.
_DATA_DOCS: dict[str, list[str]] = {}


def _collect_data_docs() -> None:
    import importlib
    import inspect
    import pkgutil

    import saltation

    for info in pkgutil.iter_modules(saltation.__path__, "saltation."):
        if info.name.rpartition(".")[2].startswith("_"):
            continue
        module = importlib.import_module(info.name)
        for name in getattr(module, "__all__", []):
            value = getattr(module, name)
            if inspect.isclass(value) or inspect.isroutine(value) or inspect.ismodule(value):
                continue
            lines = _defining_comment(info.name, name)
            if lines:
                _DATA_DOCS[f"{info.name}.{name}"] = lines


def _analyser_sees_public_data() -> None:
    """Let autodoc's analyser of a lazily loaded package see the comments of its public data.

    autodoc documents a module's datum only where the module's own source comments its
    assignment; a lazily loaded package assigns none (``__init__.pyi`` names them), so its
    analyser is given the comments found in the defining modules (:data:`_DATA_DOCS`).
    """
    from sphinx.pycode import ModuleAnalyzer

    analyze = ModuleAnalyzer.analyze

    def analyze_with_public_data(self) -> None:
        analyze(self)
        for key, lines in _DATA_DOCS.items():
            module, _, name = key.rpartition(".")
            if module == self.modname:
                self.attr_docs.setdefault(("", name), lines)

    ModuleAnalyzer.analyze = analyze_with_public_data


def setup(app):
    _collect_data_docs()
    _analyser_sees_public_data()
    app.connect("build-finished", _copy_executed_notebooks)
    app.connect("env-updated", _remember_python_lookups)
    for event in ("description", "options", "epilog"):
        app.connect(f"sphinx-click-process-{event}", _plain_click_text)
    app.connect("sphinx-click-process-arguments", _named_click_arguments)
    return {"parallel_read_safe": True}
