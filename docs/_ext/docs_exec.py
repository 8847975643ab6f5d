"""What the documentation runs and generates, shared by the site build and the tests.

No Sphinx here (the tests import this module with or without the ``docs`` extra):

* :func:`python_blocks` finds the ```` ```python ```` blocks of a Markdown page,
  :func:`run_snippet` runs one of them and :func:`run_example` one script of
  ``docs/examples``, each in a fresh interpreter from a scratch folder — what
  ``tests/test_docs_snippets.py`` and ``tests/test_docs_examples.py`` assert and what the site
  build (``docs/_ext/tapgrowth_sphinx.py``) executes, so that the two cannot disagree;
* :func:`cli_pages` writes the command-line reference from the click group itself (the text
  of every option is click's own help record: unit (metavar), range and default as
  ``tapgrowth CMD --help`` prints them, never typed by hand);
* :func:`api_modules` lists the public modules whose docstrings make the API reference;
* :func:`remote_assets` finds what a built page would fetch from the network.
"""

from __future__ import annotations

import importlib
import inspect
import os
import pkgutil
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
EXAMPLES = DOCS / "examples"

#: a fenced Python block: ```python, a newline, its code, the closing fence
PYTHON_BLOCK = re.compile(r"```python\n(.*?)```", re.S)


def python_blocks(text: str) -> list[str]:
    """The code of every ```` ```python ```` block of a Markdown text, in order."""
    return PYTHON_BLOCK.findall(text)


def snippet_pages() -> list[Path]:
    """The pages whose Python blocks must run: README.md and docs/*.md."""
    return [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]


def example_scripts() -> list[Path]:
    """The scripts of docs/examples, each run as ``python SCRIPT OUTDIR``."""
    return sorted(EXAMPLES.glob("*.py"))


def run_snippet(code: str, workdir: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """Run ``code`` with ``python -c`` from ``workdir``, which sees the repository's tests/ and
    docs/ (symlinks), so that a block may read tests/data and write what it likes; matplotlib
    without a display."""
    for name in ("tests", "docs"):
        link = workdir / name
        if not link.exists():
            os.symlink(ROOT / name, link)
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, "-c", code],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def run_example(
    script: Path, outdir: Path, timeout: float = 300
) -> subprocess.CompletedProcess[str]:
    """Run ``python SCRIPT OUTDIR`` from ``outdir``."""
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, str(script), str(outdir)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=outdir,
        env=env,
    )


# -- the API reference ---------------------------------------------------------------------------


def api_modules(package: str = "tapgrowth") -> list[str]:
    """Every public module of ``package``: no component starting with ``_`` (``_jit``,
    ``cli._spectrum``, ``__main__``), the package and each subpackage included."""
    pkg = importlib.import_module(package)
    names = [package]
    for info in pkgutil.walk_packages(pkg.__path__, prefix=package + "."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        names.append(info.name)
    return sorted(names)


def public_members(
    module: str,
) -> tuple[list[str] | None, list[tuple[str, str]], list[str]]:
    """From the ``__all__`` of ``module``: (names defined there, to document; [(name, where it
    is defined)] re-exported; names its ``__getattr__`` computes on first use); (None, [], [])
    when it has no ``__all__`` (autodoc then takes what is defined in the module).  A name is
    "defined here" unless it is a class, function or module whose ``__module__`` is another
    module."""
    mod = importlib.import_module(module)
    names = getattr(mod, "__all__", None)
    if names is None:
        return None, [], []
    own: list[str] = []
    reexported: list[tuple[str, str]] = []
    lazy: list[str] = []
    for name in names:
        obj = getattr(mod, name)
        if name not in vars(mod):  # computed by the module's __getattr__ on first use
            lazy.append(name)
            continue
        if inspect.ismodule(obj):
            reexported.append((name, obj.__name__))
            continue
        home = getattr(obj, "__module__", None)
        if (inspect.isclass(obj) or callable(obj)) and home and home != module:
            reexported.append((name, f"{home}.{getattr(obj, '__qualname__', name)}"))
        else:
            own.append(name)
    return own, reexported, lazy


# -- the command-line reference ------------------------------------------------------------------

_RST_SPECIAL = re.compile(r"([\\`*_|\[\]<>:])")


def rst_text(text: str) -> str:
    """``text`` as literal reStructuredText: every markup character escaped, and the first
    character too when it is not a letter (no list, title or comment is started)."""
    out = _RST_SPECIAL.sub(r"\\\1", text)
    if out and not out[0].isalpha() and out[0] != "\\":
        out = "\\" + out
    return out


def _paragraphs(text: str) -> Iterator[tuple[bool, str]]:
    """(verbatim, text) for each paragraph of a click help text; ``\\b`` marks a verbatim one,
    as in click."""
    for para in re.split(r"\n\s*\n", inspect.cleandoc(text)):
        lines = para.splitlines()
        if lines and lines[0].strip() == "\b":
            yield True, "\n".join(lines[1:])
        elif para.strip():
            yield False, " ".join(line.strip() for line in lines)


def _help_rst(text: str, indent: str = "") -> list[str]:
    out: list[str] = []
    for verbatim, para in _paragraphs(text):
        if verbatim:
            out += [indent + "::", ""] + [indent + "   " + line for line in para.splitlines()]
        else:
            out.append(indent + rst_text(para))
        out.append("")
    return out


def command_tree(group: Any = None) -> list[tuple[tuple[str, ...], Any]]:
    """(path, command) for the group and every command under it, depth first, as click
    resolves them (the lazy group included: ``list_commands`` / ``get_command``)."""
    import click

    if group is None:
        from tapgrowth.cli import main as group

    out: list[tuple[tuple[str, ...], Any]] = []

    def walk(cmd: click.Command, path: tuple[str, ...], ctx: click.Context) -> None:
        out.append((path, cmd))
        if isinstance(cmd, click.Group):
            for name in cmd.list_commands(ctx):
                sub = cmd.get_command(ctx, name)
                if sub is None:
                    raise RuntimeError(f"{' '.join(path)} lists {name!r} but has no such command")
                walk(sub, (*path, name), _ctx(sub, name, ctx))

    walk(group, (), _ctx(group, "tapgrowth", None))
    return out


def page_name(path: tuple[str, ...]) -> str:
    """The page of a command: ``index`` for the group, ``dynamics-approach-retract``."""
    return "-".join(path) if path else "index"


def _context(path: tuple[str, ...]) -> Any:
    import click

    from tapgrowth.cli import main

    ctx = _ctx(main, "tapgrowth", None)
    cmd: click.Command = main
    for name in path:
        assert isinstance(cmd, click.Group)
        cmd = cmd.get_command(ctx, name)
        ctx = _ctx(cmd, name, ctx)
    return ctx


def _ctx(cmd: Any, name: str, parent: Any) -> Any:
    """The context click makes for ``cmd`` (its ``context_settings``: ``-h`` as well as
    ``--help``, inherited by the subcommands), without parsing anything."""
    import click

    return click.Context(cmd, info_name=name, parent=parent, **cmd.context_settings)


def command_rst(path: tuple[str, ...], cmd: Any, children: list[tuple[str, ...]]) -> str:
    """The reStructuredText page of one command, from click: usage, help, arguments, every
    option with click's help record (metavar with the unit, help, range, default)."""
    import click

    ctx = _context(path)
    title = " ".join(("tapgrowth", *path))
    lines = [f".. _cli-{page_name(path)}:", "", f"``{title}``", "=" * (len(title) + 4), ""]
    lines += [
        "*Generated from the click command at build time: what* ``" + title + " --help`` *prints.*",
        "",
    ]
    usage = " ".join(cmd.collect_usage_pieces(ctx))
    lines += [".. code-block:: text", "", f"   Usage: {ctx.command_path} {usage}", ""]
    if cmd.help:
        lines += _help_rst(cmd.help)
    args = [p for p in cmd.get_params(ctx) if isinstance(p, click.Argument)]
    if args:
        lines += ["Arguments", "---------", ""]
        for a in args:
            meta = a.make_metavar(ctx) if _takes_ctx(a.make_metavar) else a.make_metavar()
            lines += [f"``{meta}``", f"   {rst_text(_argument_doc(a))}", ""]
    opts = [p for p in cmd.get_params(ctx) if isinstance(p, click.Option)]
    records = [(p, p.get_help_record(ctx)) for p in opts]
    records = [(p, r) for p, r in records if r is not None]
    if records:
        lines += ["Options", "-------", ""]
        for _p, (names, text) in records:
            lines += [f"``{names}``"]
            body = _help_rst(text, "   ") if text.strip() else ["   \\"]
            lines += body if body[-1] == "" else [*body, ""]
    if children:
        lines += ["Commands", "--------", ""]
        for child in children:
            sub = cmd.get_command(ctx, child[-1])
            short = sub.get_short_help_str(limit=300)
            lines += [f"* :doc:`{child[-1]} <{page_name(child)}>`: {rst_text(short)}"]
        lines += ["", ".. toctree::", "   :hidden:", ""]
        lines += [f"   {page_name(c)}" for c in children]
        lines.append("")
    return "\n".join(lines)


def _takes_ctx(f: Any) -> bool:
    return "ctx" in inspect.signature(f).parameters


def _argument_doc(arg: Any) -> str:
    kind = arg.type.name.upper() if getattr(arg.type, "name", None) else "VALUE"
    many = ", any number" if arg.nargs == -1 else ""
    need = "required" if arg.required else "optional"
    return f"{kind} ({need}{many})"


def cli_pages(outdir: Path) -> dict[tuple[str, ...], Path]:
    """Write one page per command (and group) of ``tapgrowth`` into ``outdir``; return them."""
    outdir.mkdir(parents=True, exist_ok=True)
    tree = command_tree()
    pages: dict[tuple[str, ...], Path] = {}
    for path, cmd in tree:
        children = [p for p, _ in tree if len(p) == len(path) + 1 and p[: len(path)] == path]
        page = outdir / f"{page_name(path)}.rst"
        text = command_rst(path, cmd, children)
        if not path:
            text = text.replace(
                "=" * (len("tapgrowth") + 4) + "\n",
                "=" * (len("tapgrowth") + 4) + "\n\n"
                "The command-line reference: one page per command, generated from the click "
                "commands.\n",
                1,
            )
        _write_if_changed(page, text)
        pages[path] = page
    return pages


def _write_if_changed(path: Path, text: str) -> None:
    """Write ``text`` unless the file holds it already (so Sphinx rereads only what changed)."""
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


# -- offline -------------------------------------------------------------------------------------

_REMOTE_HTML = re.compile(
    r"<(script|link|img|iframe|source|video|audio|embed|object)\b[^>]*?"
    r"\b(src|href|data)\s*=\s*[\"']?((?:https?:)?//[^\"'\s>]+)",
    re.I,
)
_REMOTE_CSS = re.compile(r"(?:@import\s+(?:url\()?|url\()\s*[\"']?((?:https?:)?//[^\"')\s]+)", re.I)


def remote_assets(site: Path) -> list[tuple[Path, str]]:
    """(file, URL) for every script, style, font, image or frame that a page of ``site``
    (its .html, .css and .js files) would load from the network; links (``<a href>``) are not
    loads and are allowed."""
    found: list[tuple[Path, str]] = []
    for path in sorted(site.rglob("*")):
        if path.suffix == ".html":
            text = path.read_text(errors="replace")
            found += [(path, m.group(3)) for m in _REMOTE_HTML.finditer(text)]
            for style in re.findall(r"<style\b[^>]*>(.*?)</style>", text, re.S | re.I):
                found += [(path, m.group(1)) for m in _REMOTE_CSS.finditer(style)]
        elif path.suffix == ".css":
            found += [
                (path, m.group(1)) for m in _REMOTE_CSS.finditer(path.read_text("utf-8", "replace"))
            ]
    return found
