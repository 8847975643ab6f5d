"""The documentation site (``python docs/build.py``): its command-line reference has a page for
every click command with every option as ``--help`` prints it, its API reference a page for
every public module, and the offline check finds a remote script, style or font.

Skipped without the ``docs`` extra (``pip install -e ".[docs]"``); ``.ci/run`` installs it and
runs this file before building the site."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("sphinx", reason="the docs extra is not installed (pip install -e '.[docs]')")
pytest.importorskip("myst_parser", reason="the docs extra is not installed")
pytest.importorskip("furo", reason="the docs extra is not installed")

import click
from click.testing import CliRunner

from tapgrowth.cli import main

ROOT = Path(__file__).parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import docs_exec  # noqa: E402


def _commands() -> list[tuple[str, ...]]:
    """Every command path, from click's own description of the group (``to_info_dict``
    resolves the lazy group through ``list_commands``/``get_command``)."""
    info = main.to_info_dict(click.Context(main, info_name="tapgrowth"))
    out: list[tuple[str, ...]] = []

    def walk(node: dict, path: tuple[str, ...]) -> None:
        out.append(path)
        for name, sub in node.get("commands", {}).items():
            walk(sub, (*path, name))

    walk(info, ())
    return out


def _plain(rst: str) -> str:
    """The page's text without markup or whitespace (escapes and literals undone)."""
    return re.sub(r"\s+", "", rst.replace("``", "").replace("\\", ""))


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[tuple[str, ...], Path]:
    return docs_exec.cli_pages(tmp_path_factory.mktemp("cli"))


def test_every_command_has_a_page(pages):
    commands = _commands()
    assert len(commands) >= 10  # the group, nine commands, dynamics' subcommand
    assert sorted(pages) == sorted(commands)
    for path, page in pages.items():
        assert page.name == f"{docs_exec.page_name(path)}.rst"


def test_every_option_as_help_prints_it(pages):
    runner = CliRunner()
    n_extras = n_ranges = 0
    for path in _commands():
        result = runner.invoke(main, [*path, "--help"], terminal_width=100)
        assert result.exit_code == 0, result.output
        helptext = result.output.split("Options:", 1)[1].split("Commands:", 1)[0]
        page = _plain(pages[path].read_text())
        names = set(re.findall(r"(?<![\w-])--[a-z0-9][a-z0-9-]*", helptext))
        assert names, path
        for name in names:
            assert name in page, (path, name)
        # every bracketed extra (choices, [default: ...], [x>=0], [required]) and every
        # "Allowed: ..." range, exactly as --help prints it
        flat = re.sub(r"\s+", "", helptext)
        extras = re.findall(r"\[[^\[\]]*\]", flat)
        ranges = re.findall(r"Allowed:[\[(][^\])]*[\])][^.]*\.", flat)
        for extra in extras + ranges:
            assert extra in page, (path, extra)
        n_extras += len(extras)
        n_ranges += len(ranges)
    # the simulate and dynamics parameters alone give dozens of each
    assert n_extras > 100 and n_ranges > 30, (n_extras, n_ranges)


def test_group_pages_link_their_commands(pages):
    for path in _commands():
        children = [c for c in _commands() if len(c) == len(path) + 1 and c[: len(path)] == path]
        text = pages[path].read_text()
        for child in children:
            assert f"   {docs_exec.page_name(child)}\n" in text, (path, child)


def test_api_reference_covers_every_subpackage():
    src = ROOT / "src" / "tapgrowth"
    subpackages = {
        f"tapgrowth.{p.parent.name}"
        for p in src.glob("*/__init__.py")
        if not p.parent.name.startswith("_")
    }
    modules = set(docs_exec.api_modules())
    assert subpackages and subpackages <= modules
    assert {f"tapgrowth.{p.stem}" for p in src.glob("[!_]*.py")} <= modules
    assert not [m for m in modules if any(part.startswith("_") for part in m.split("."))]


def test_reexported_names_are_linked_not_documented_twice():
    own, reexported, lazy = docs_exec.public_members("tapgrowth.analysis")
    assert own == [] and lazy == []
    assert ("Curve", "tapgrowth.io.curves.Curve") in reexported
    own, _, lazy = docs_exec.public_members("tapgrowth.io")
    assert own is not None and "load" in own and "FORMATS" not in own
    assert lazy == ["FORMATS"]


def test_offline_check_finds_remote_loads(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "ok.html").write_text(
        '<script src="_static/a.js"></script><link rel="stylesheet" href="_static/s.css">'
        '<a href="https://example.org/paper">a link is not a load</a>'
    )
    (tmp_path / "sub" / "bad.html").write_text(
        "<head><script defer src='https://cdn.example.net/mathjax.js'></script>"
        '<link href="//fonts.example.com/css?family=Roboto" rel="stylesheet">'
        "<style>@import url(https://fonts.example.com/x.css);</style></head>"
    )
    (tmp_path / "s.css").write_text("@font-face { src: url('https://fonts.example.com/r.woff2') }")
    found = sorted(u for _, u in docs_exec.remote_assets(tmp_path))
    assert found == [
        "//fonts.example.com/css?family=Roboto",
        "https://cdn.example.net/mathjax.js",
        "https://fonts.example.com/r.woff2",
        "https://fonts.example.com/x.css",
    ]


def test_rst_text_escapes_markup():
    from docutils.core import publish_doctree

    text = "*J0·F_ext* `x` |z| 2: a [default: 3nm] <b> -- - item"
    tree = publish_doctree(
        docs_exec.rst_text(text), settings_overrides={"report_level": 5, "halt_level": 5}
    )
    assert tree.astext() == text
    assert len(tree.children) == 1 and tree.children[0].tagname == "paragraph"


def _build(src: Path, out: Path) -> subprocess.CompletedProcess[str]:
    (src / "conf.py").write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(ROOT / 'docs' / '_ext')!r})\n"
        "extensions = ['myst_parser', 'tapgrowth_sphinx']\n"
        "tapgrowth_generate = False\n"
        "html_theme = 'furo'\n"
    )
    return subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-q", "-b", "html", str(src), str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_a_failing_block_or_a_remote_load_fails_the_build(tmp_path):
    """The build's own failure paths, on a two-page site: a block that raises and a page that
    loads a script from a CDN each fail it, naming the page; without them it passes."""
    src = tmp_path / "src"
    src.mkdir()
    ok = "# Good\n\n```python\nimport tapgrowth\nprint(tapgrowth.__version__)\n```\n"
    (src / "index.md").write_text(ok + "\n```{toctree}\nother\n```\n")
    (src / "other.md").write_text(
        "# Bad\n\n```python\nraise SystemExit('this block fails')\n```\n\n"
        '<script src="https://cdn.example.net/x.js"></script>\n'
    )
    proc = _build(src, tmp_path / "out")
    assert proc.returncode != 0
    assert "docs/other.md, python block 0" in proc.stderr
    assert "this block fails" in proc.stderr
    assert "other.html loads https://cdn.example.net/x.js" in proc.stderr
    assert "index.md" not in proc.stderr  # the good page's block ran and passed
    (src / "other.md").write_text("# Fine\n")
    proc = _build(src, tmp_path / "out2")
    assert proc.returncode == 0, proc.stderr
