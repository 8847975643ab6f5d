"""The data page's deflection sensitivity and spring constant: passed to the reader as the
command line's ``--deflection-sensitivity`` and ``--spring-constant`` are, with the same
range check and message."""

from __future__ import annotations

from pathlib import Path

import pytest
from app_support import needs_panel
from click.testing import CliRunner

from tapgrowth.app.files import AppConfig
from tapgrowth.cli import main
from tapgrowth.errors import ParameterError

DATA = Path(__file__).parents[1] / "data" / "bruker_nanoscope"
ICON = DATA / "BrukerReader_ForceCurve_Sapphire_TAP525.001"


def _map(tmp_path: Path) -> Path:
    """A synthetic tapping-mode NanoScope map (tests/io/make_nanoscope.py)."""
    import sys

    sys.path.insert(0, str(Path(__file__).parents[1] / "io"))
    import make_nanoscope as mk

    p = tmp_path / "map.spm"
    mk.make_nanoscope(p, shape=(2, 2), samples=128)
    return p


def test_open_file_applies_the_overrides(tmp_path: Path) -> None:
    from tapgrowth.app.data import open_file

    p = _map(tmp_path)
    opened = open_file(p, p.name, deflection_sensitivity=60e-9, spring_constant=3.0)
    md = opened.curves[0].metadata
    assert md.spring_constant == 3.0 and md.deflection_sensitivity == 60e-9
    assert md.sources["spring_constant"] == "--spring-constant"
    assert (opened.deflection_sensitivity, opened.spring_constant) == (60e-9, 3.0)
    plain = open_file(p, p.name)
    assert plain.curves[0].metadata.spring_constant != 3.0


def test_checked_input_refuses_as_the_command_line_does() -> None:
    from tapgrowth.app.data import checked_input
    from tapgrowth.params import Cantilever

    assert checked_input("", Cantilever, "spring_constant", "--spring-constant") is None
    assert checked_input("0.1N/m", Cantilever, "spring_constant", "--spring-constant") == 0.1
    with pytest.raises(ParameterError) as err:
        checked_input("-1", Cantilever, "spring_constant", "--spring-constant")
    cli = CliRunner().invoke(main, ["inspect", str(ICON), "--spring-constant", "-1"])
    assert cli.exit_code == 2
    assert cli.output.strip() == f"error: {err.value}"


@needs_panel
def test_the_page_has_the_two_inputs_and_passes_them(tmp_path: Path) -> None:
    from tapgrowth.app.data import DataPage

    p = _map(tmp_path)
    page = DataPage(AppConfig())
    page.deflection_sensitivity.value = "60nm/V"
    page.spring_constant.value = "3N/m"
    page.open_path(p, p.name)
    assert not page.message.visible
    assert page.opened is not None and page.opened.spring_constant == 3.0
    assert page.curve is not None and page.curve.metadata.spring_constant == 3.0
    assert "spring constant 3 N/m (--spring-constant)" in page.info.object
    page.spring_constant.value = "0"
    page.open_path(p, p.name)
    assert page.message.visible and "--spring-constant = 0" in page.message.object
    page.close()
