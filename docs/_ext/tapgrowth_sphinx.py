"""The Sphinx side of the documentation site (``docs/conf.py`` loads it).

At ``builder-inited`` it writes ``docs/reference/`` (generated, not in git): the command-line
reference (one page per click command, :func:`docs_exec.cli_pages`), the API reference (one
page per public module, autodoc), the examples and the figures; then it starts, two at a time
in fresh interpreters, everything the build executes:

* every ```` ```python ```` block of docs/*.md (:func:`docs_exec.run_snippet`, as
  ``tests/test_docs_snippets.py`` runs them);
* every script of docs/examples (:func:`docs_exec.run_example`); its page shows its source,
  what it printed and every PNG it wrote;
* ``tapgrowth reproduce`` (:func:`tapgrowth.reproduce.run_all`) into
  ``docs/reference/figures``: the figures page shows each figure with its caption and the
  table of paper checks.

A page that shows an output waits for its run when Sphinx reads it.  At ``build-finished`` a
failed block, example or reproduce is an error naming it, with the end of its stderr, and
fails the build (whatever ``-W`` says), and so does any
page that would load a script, style, font or image from the network
(:func:`docs_exec.remote_assets`): the site is built and read offline.
"""

from __future__ import annotations

import csv
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sphinx.application import Sphinx
from sphinx.util import logging

sys.path.insert(0, str(Path(__file__).parent))
import docs_exec

LOG = logging.getLogger(__name__)
GENERATED = "reference"
WORKERS = 2
# a run that takes longer is taken as hung (about 10 s each on an idle 2-core machine, 12 s for
# reproduce; generous, so that a loaded CI machine does not fail a correct build)
TIMEOUT = 1800


@dataclass
class Run:
    """One thing the build executes."""

    what: str  # "docs/data.md, python block 3", ...
    future: Future[tuple[int, str, str]]
    seconds: list[float] = field(default_factory=list)


def _timed(runs: list[float], f: Any, *args: Any) -> tuple[int, str, str]:
    t0 = time.perf_counter()
    try:
        proc = f(*args)
        return proc.returncode, proc.stdout, proc.stderr
    finally:
        runs.append(time.perf_counter() - t0)


def _snippet(code: str) -> Any:
    with tempfile.TemporaryDirectory(prefix="tapgrowth-docs-") as tmp:
        return docs_exec.run_snippet(code, Path(tmp), TIMEOUT)


# the figures the build does not regenerate, and why (shown on the figures page)
NOT_REGENERATED = {
    "fig11_study": "its five posterior samplings cost 18-19 s of CPU, more than all the other "
    "figures together (docs/reproduce.md); it is in the report of ``tapgrowth reproduce`` and "
    'its findings in docs/paper-notes.md, "Sec. IV\'s open question"',
}

# run_all, then the figures' titles and captions as JSON for the page
_REPRODUCE = """
import json, sys
from pathlib import Path
from tapgrowth.reproduce import figure_modules, run_all
only = [i for i in figure_modules() if i not in sys.argv[2].split(",")]
report = run_all(sys.argv[1], only=only, command="tapgrowth reproduce (documentation build)")
figures = [{"id": f.id, "title": f.title, "caption": f.caption, "png": f.png.name}
           for f in report.figures]
Path(sys.argv[1], "figures.json").write_text(json.dumps(figures))
"""


def _reproduce(outdir: Path) -> Any:
    if outdir.exists():
        shutil.rmtree(outdir)
    outdir.mkdir(parents=True)
    return subprocess.run(
        [sys.executable, "-c", _REPRODUCE, str(outdir), ",".join(NOT_REGENERATED)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )


def _example(script: Path, outdir: Path) -> Any:
    if outdir.exists():
        shutil.rmtree(outdir)
    outdir.mkdir(parents=True)
    return docs_exec.run_example(script, outdir, TIMEOUT)


class Builds:
    """The runs of one build, started at ``builder-inited``."""

    def __init__(self, app: Sphinx) -> None:
        self.src = Path(app.srcdir)
        self.gen = self.src / GENERATED
        self.pool = ThreadPoolExecutor(max_workers=WORKERS)
        self.runs: list[Run] = []
        self.examples: dict[str, Run] = {}
        self.reproduce: Run | None = None
        self.t0 = time.perf_counter()

    def start(self, what: str, f: Any, *args: Any) -> Run:
        secs: list[float] = []
        run = Run(what, self.pool.submit(_timed, secs, f, *args), secs)
        self.runs.append(run)
        return run

    def failures(self) -> list[str]:
        out = []
        for run in self.runs:
            try:
                rc, _out, err = run.future.result()
            except Exception as e:  # a timeout or an OSError starting it
                out.append(f"{run.what}: {type(e).__name__}: {e}")
                continue
            if rc != 0:
                out.append(f"{run.what}: exit code {rc}\n{err[-3000:]}")
        return out


def _generate(app: Sphinx) -> None:
    b = Builds(app)
    app.tapgrowth_builds = b  # type: ignore[attr-defined]
    gen = b.gen
    if not app.config.tapgrowth_generate:  # only the pages' blocks (tests/test_docs_site.py)
        _start_snippets(b)
        return
    gen.mkdir(exist_ok=True)
    # long runs first, so that two workers end together
    b.reproduce = b.start("tapgrowth reproduce (the figures page)", _reproduce, gen / "figures")
    for script in docs_exec.example_scripts():
        b.examples[script.stem] = b.start(
            f"docs/examples/{script.name}", _example, script, gen / "examples" / script.stem
        )
    _start_snippets(b)
    docs_exec.cli_pages(gen / "cli")
    _api_pages(gen / "api")
    _example_stubs(gen / "examples")
    docs_exec._write_if_changed(gen / "figures.rst", "Figures\n=======\n")


def _start_snippets(b: Builds) -> None:
    for page in sorted(b.src.glob("*.md")):
        for i, code in enumerate(docs_exec.python_blocks(page.read_text())):
            b.start(
                f"docs/{page.name}, python block {i} (tests/test_docs_snippets.py id "
                f"{page.name}-{i})",
                _snippet,
                code,
            )


def _api_pages(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    modules = docs_exec.api_modules()
    for name in modules:
        own, reexported, lazy = docs_exec.public_members(name)
        title = f"``{name}``"
        lines = [title, "=" * len(title), "", f".. automodule:: {name}"]
        if own is None:  # no __all__: autodoc's choice (defined here, documented)
            lines += ["   :members:"]
        elif own:
            lines += ["   :members: " + ", ".join(own)]
        lines += ["   :show-inheritance:", ""]
        for n in lazy:
            # not autodoc: the value's own docstring would be its type's (dict's)
            lines += [f".. py:data:: {name}.{n}", ""]
            lines += [f"   Computed on first use (``{name}.__getattr__``; see its source).", ""]
        if reexported:
            lines += ["Also exported here (documented where they are defined):", ""]
            lines += [f"* :py:obj:`{n} <{target}>`" for n, target in reexported]
            lines.append("")
        docs_exec._write_if_changed(out / f"{name}.rst", "\n".join(lines))
    index = [
        "API reference",
        "=============",
        "",
        "Generated from the docstrings at build time: every public module of ``tapgrowth`` "
        "(a module or package whose name has no leading underscore), its public members "
        "(``__all__`` where the module defines it).  SI units throughout.",
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "",
        *[f"   {name}" for name in modules],
        "",
    ]
    docs_exec._write_if_changed(out / "index.rst", "\n".join(index))


def _example_stubs(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    scripts = docs_exec.example_scripts()
    for script in scripts:
        docs_exec._write_if_changed(out / f"{script.stem}.rst", f"{script.name}\n")
    others = sorted(p for p in docs_exec.EXAMPLES.iterdir() if p.suffix != ".py")
    index = [
        "Examples",
        "========",
        "",
        "The scripts of ``docs/examples``, each run by the build (``python SCRIPT OUTDIR``, as "
        "``tests/test_docs_examples.py`` runs them): their source, what they printed and the "
        "figures they wrote.  A failing example fails the build.",
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "",
        *[f"   {s.stem}" for s in scripts],
        "",
    ]
    for other in others:
        index += [
            f"``{other.name}``",
            "-" * (len(other.name) + 4),
            "",
            f".. literalinclude:: /examples/{other.name}",
            f"   :language: {'toml' if other.suffix == '.toml' else 'text'}",
            "",
        ]
    docs_exec._write_if_changed(out / "index.rst", "\n".join(index))


def _wait(run: Run) -> tuple[int, str, str] | None:
    try:
        return run.future.result()
    except Exception:
        return None  # reported at build-finished


def _example_page(b: Builds, stem: str) -> str:
    run = b.examples[stem]
    res = _wait(run)
    name = f"{stem}.py"
    lines = [
        name,
        "=" * len(name),
        "",
        f".. literalinclude:: /examples/{name}",
        "   :language: python",
        "",
    ]
    if res is None or res[0] != 0:
        return "\n".join([*lines, "*(this example failed: the build fails)*", ""])
    _, stdout, _ = res
    if stdout.strip():
        lines += ["What it prints", "--------------", "", ".. code-block:: text", ""]
        lines += ["   " + line for line in stdout.rstrip().splitlines()]
        lines.append("")
    outdir = b.gen / "examples" / stem
    pngs = sorted(outdir.rglob("*.png"))
    if pngs:
        lines += ["What it draws", "-------------", ""]
        for png in pngs:
            rel = png.relative_to(b.src).as_posix()
            lines += [f".. figure:: /{rel}", "   :width: 90%", "", f"   ``{png.name}``", ""]
    return "\n".join(lines)


def _figures_page(b: Builds) -> str:
    assert b.reproduce is not None
    res = _wait(b.reproduce)
    lines = [
        "Figures",
        "=======",
        "",
        "Every figure of ``tapgrowth reproduce``, regenerated by this build "
        "(:func:`tapgrowth.reproduce.run_all`; the report's ``index.html`` holds the same), "
        "with its caption, then the table of the paper's numbers against the package's "
        "(``paper_checks.csv``).",
        "",
        *[f"Not regenerated here: ``{k}``, because {v}." for k, v in NOT_REGENERATED.items()],
        "",
    ]
    if res is None or res[0] != 0:
        return "\n".join([*lines, "*(tapgrowth reproduce failed: the build fails)*", ""])
    outdir = b.gen / "figures"
    for fig in json.loads((outdir / "figures.json").read_text()):
        title = f"{fig['id']}: {fig['title']}"
        lines += [f".. _figure-{fig['id']}:", "", docs_exec.rst_text(title)]
        lines += ["-" * (2 * len(title) + 2), ""]
        lines += [f".. figure:: /{GENERATED}/figures/{fig['png']}", "   :width: 100%", ""]
        lines += _caption(fig["caption"])
    checks = outdir / "paper_checks.csv"
    if checks.exists():
        with checks.open(newline="") as f:
            rows = list(csv.reader(f))
        lines += ["Paper checks", "------------", "", ".. list-table::", "   :header-rows: 1", ""]
        for row in rows:
            lines.append("   * - " + docs_exec.rst_text(row[0]) if row else "   * -")
            lines += ["     - " + (docs_exec.rst_text(c) if c else "\\") for c in row[1:]]
        lines.append("")
    return "\n".join(lines)


def _caption(text: str) -> list[str]:
    return ["   " + docs_exec.rst_text(" ".join(text.split())), ""]


def _source_read(app: Sphinx, docname: str, source: list[str]) -> None:
    b: Builds = app.tapgrowth_builds  # type: ignore[attr-defined]
    if docname == f"{GENERATED}/figures":
        source[0] = _figures_page(b)
    elif docname.startswith(f"{GENERATED}/examples/") and docname.rsplit("/", 1)[1] in b.examples:
        source[0] = _example_page(b, docname.rsplit("/", 1)[1])


def _finished(app: Sphinx, exception: BaseException | None) -> None:
    b: Builds | None = getattr(app, "tapgrowth_builds", None)
    if b is None:
        return
    failures = b.failures()
    b.pool.shutdown()
    busy = sum(s for r in b.runs for s in r.seconds)
    LOG.info(
        f"tapgrowth: executed {len(b.runs)} code blocks, examples and reproduce "
        f"({busy:.0f} s in {WORKERS} workers)"
    )
    if exception is not None:
        return
    if app.builder.format == "html":
        remote = docs_exec.remote_assets(Path(app.outdir))
        failures += [
            f"{p.relative_to(app.outdir)} loads {html.unescape(u)} from the network "
            "(the site must build and read offline)"
            for p, u in remote
        ]
    for failure in failures:
        LOG.error(f"tapgrowth: {failure}")
    if failures:  # fails the build with or without -W
        app.statuscode = 1


_TABLE_ROW = re.compile(r"^\s*[|+]")


def _docstring(app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    """The docstrings write |x| for an absolute value or a norm, never a substitution (the
    package defines none): escape every bar outside a table row."""
    for i, line in enumerate(lines):
        if "|" in line and not _TABLE_ROW.match(line):
            lines[i] = re.sub(r"(?<!\\)\|", r"\\|", line)


def setup(app: Sphinx) -> dict[str, Any]:
    # False: run the pages' python blocks only, generate nothing (a test's small site)
    app.add_config_value("tapgrowth_generate", True, "env", bool)
    app.setup_extension("sphinx.ext.autodoc")
    app.connect("autodoc-process-docstring", _docstring)
    app.connect("builder-inited", _generate)
    app.connect("source-read", _source_read)
    app.connect("build-finished", _finished)
    return {"parallel_read_safe": False, "parallel_write_safe": True}
