"""A ``.jpk-qi-data`` map (synthetic: no public file exists) opened through the registry,
lazily, pixel by pixel.

``make_jpk.write_ac_qi_data`` writes the force map's pixels under JPK's QI file header
(``spm-quantitative-image-data-file``, ``quantitative-imaging-map.*`` grid keys, numbered
left to right) and the real QI series' pixel header; each pixel's designed onset is the
truth the growth rate must find at that pixel.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from make_jpk import AC, write_ac_qi_data

from tapgrowth.analysis.rates import growth_rate
from tapgrowth.io import registry
from tapgrowth.io.jpk import JpkFile, parse_properties, pixel_refs

NY, NX, NPTS = 4, 5, 120


@pytest.fixture(scope="module")
def qi(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, np.ndarray]]:
    path = tmp_path_factory.mktemp("qi") / "map.jpk-qi-data"
    return path, write_ac_qi_data(path, NY, NX, n_points=NPTS, noise=0.0)


def test_qi_header_keys(qi: tuple[Path, dict[str, np.ndarray]]) -> None:
    import zipfile

    path, _ = qi
    with zipfile.ZipFile(path) as z:
        head = parse_properties(z.read("header.properties"))
        pixel = parse_properties(z.read("index/7/header.properties"))
    assert head["jpk-data-file"] == "spm-quantitative-image-data-file"
    assert head["type"] == "quantitative-imaging-map"
    assert head["quantitative-imaging-map.position-pattern.grid.ilength"] == str(NX)
    assert head["quantitative-imaging-map.position-pattern.grid.jlength"] == str(NY)
    assert head["quantitative-imaging-map.indexes.max"] == str(NY * NX - 1)
    assert not any(k.startswith("force-scan-map.") for k in head)
    assert pixel["type"] == "quantitative-imaging-series"
    assert pixel["quantitative-imaging-series.header.position-index"] == "7"


def test_qi_data_opens_as_a_lazy_map_through_the_registry(
    qi: tuple[Path, dict[str, np.ndarray]],
) -> None:
    path, design = qi
    assert registry.detect(path).name == "jpk"
    m = registry.open_map(path)
    assert isinstance(m, JpkFile)
    reads: list[str] = []
    orig = m._member

    def spy(name: str) -> bytes:
        reads.append(name)
        return orig(name)

    m._member = spy  # type: ignore[method-assign]
    with m:
        assert m.title == "JPK QI data" and m.shape == (NY, NX) and len(m) == NY * NX
        assert m.x is not None and m.x.size == NX and m.y is not None and m.y.size == NY
        for iy, ix in ((0, 0), (3, 1), (2, 4)):
            reads.clear()
            c = m.curve(iy, ix)
            dats = {n for n in reads if n.endswith(".dat")}
            k = iy * NX + ix  # QI: every line left to right (no back and forth)
            assert dats and all(n.startswith(f"index/{k}/") for n in dats), dats
            assert c.label == f"{iy},{ix}"
            c.validate()
            r = growth_rate(c)
            assert r.ok
            step = 2e-6 / (NPTS - 1)
            assert r.onset_travel == pytest.approx(design["onset"][iy, ix], abs=1.5 * step)
            assert r.slope == pytest.approx(-design["slope"] * AC.sensitivity, rel=1e-3)


def test_qi_data_pixels_in_batches(qi: tuple[Path, dict[str, np.ndarray]]) -> None:
    path, _ = qi
    refs = pixel_refs(path)
    assert [(r.iy, r.ix) for r in refs[:7]] == [
        (0, 0),
        (0, 1),
        (0, 2),
        (0, 3),
        (0, 4),
        (1, 0),
        (1, 1),
    ]
    c = registry.pixel_curve(str(path), 2, 3)
    assert c.label == "2,3"
    registry.close_cached()
