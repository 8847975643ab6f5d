"""The README's two fresh-machine commands are the ones CI runs.

``.ci/run`` does not hold the commands: it reads them from README.md (``.ci/readme_command.py``,
the fenced block after a ``<!-- ci:NAME -->`` marker) and runs them as written.  These tests
fail when the README's "On a fresh machine" section holds other commands than the two marked
ones, when a marker holds more than one command or the wrong one, or when ``.ci/run`` stops
running what the markers hold.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
CI_RUN = ROOT / ".ci" / "run"
EXTRACT = ROOT / ".ci" / "readme_command.py"


def _section(text: str, title: str) -> str:
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## )", text, re.M | re.S)
    assert m, f"README.md: no section '## {title}'"
    return m.group(1)


def _blocks(text: str) -> list[tuple[str, list[str]]]:
    """``(marker line before the block or "", non-empty lines)`` of each fenced block."""
    out = []
    for m in re.finditer(r"(?:^(<!--[^\n]*-->)\n)?^```[a-z]*\n(.*?)^```$", text, re.M | re.S):
        out.append((m.group(1) or "", [x for x in m.group(2).splitlines() if x.strip()]))
    return out


def _extract(name: str, readme: Path = README) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(EXTRACT), name, str(readme)],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )


def test_the_fresh_machine_section_holds_exactly_the_two_marked_commands() -> None:
    blocks = _blocks(_section(README.read_text(encoding="utf-8"), "On a fresh machine"))
    assert [b[0] for b in blocks] == ["<!-- ci:main -->", "<!-- ci:test -->"]
    (_, main), (_, test) = blocks
    assert len(main) == 1 and len(test) == 1  # one command each
    assert main[0].startswith("python3 -m venv .venv && ")
    assert main[0].endswith("pip install -e . && tapgrowth reproduce")  # no extra
    assert 'pip install -e ".[test]"' in test[0] and "pytest" in test[0]


def test_the_extractor_gives_the_readme_commands() -> None:
    blocks = dict(_blocks(_section(README.read_text(encoding="utf-8"), "On a fresh machine")))
    for name in ("main", "test"):
        r = _extract(name)
        assert r.returncode == 0, r.stderr
        assert r.stdout == blocks[f"<!-- ci:{name} -->"][0] + "\n"


def test_ci_runs_the_extracted_commands_and_hard_codes_none() -> None:
    ci = CI_RUN.read_text(encoding="utf-8")
    code = "\n".join(line for line in ci.splitlines() if not line.lstrip().startswith("#"))
    for name in ("main", "test"):
        assert f'cmd=$("$PY" .ci/readme_command.py {name})' in code
    assert code.count('bash -c "$cmd"') == 2
    # neither command is typed into .ci/run (it would then run whatever the README says
    # without being checked against it)
    for name in ("main", "test"):
        assert _extract(name).stdout.strip() not in ci
    assert "tapgrowth reproduce\n" not in code and "pytest -q" not in code
    # the sections run, in this order: the README first, then the wheel, then the tests
    assert re.search(r"^SECTIONS=\(readme wheel tests\b", code, re.M)


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("<!-- ci:main -->\n```bash\na\nb\n```\n", "2 lines, expected one command"),
        ("<!-- ci:main -->\ntext\n```bash\na\n```\n", "no fenced block follows it"),
        ("<!-- ci:main -->\n```bash\na\n", "not closed"),
        ("<!-- ci:test -->\n```bash\na\n```\n", "no such marker"),
        ("<!-- ci:main -->\n```bash\na\n```\n<!-- ci:main -->\n```bash\nb\n```\n", "twice"),
    ],
)
def test_the_extractor_refuses_a_bad_marker(tmp_path: Path, body: str, message: str) -> None:
    p = tmp_path / "README.md"
    p.write_text("# x\n\n" + body, encoding="utf-8")
    r = _extract("main", p)
    assert r.returncode == 2 and r.stdout == ""
    assert message in r.stderr and str(p) in r.stderr
