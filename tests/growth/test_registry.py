"""The model contract, checked on every registered growth model."""

from __future__ import annotations

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.growth import MODELS, GrowthResult, simulate


@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_model_meets_the_contract(name):
    m = MODELS[name]
    assert m.name == name and m.title and "Eq" in m.equations
    assert m.run.__doc__ and "Eq" in (m.run.__doc__ + m.equations)
    r = simulate(GrowthParameters(), name)
    assert isinstance(r, GrowthResult) and r.model == name
    cols = r.columns()
    assert list(cols) == list(GrowthResult.COLUMNS)
    n = len(r.time)
    assert all(a.shape == (n,) and a.dtype == np.float64 for a in cols.values())
    assert not any(a.flags.writeable for a in cols.values())
    assert r.time[0] == 0.0 and r.height[0] == 0.0 and r.amplitude[0] == 1e-8
    assert set(r.options) <= set(m.options) | {"steps_per_cycle"}
    df = r.to_dataframe()
    assert list(df.columns) == list(GrowthResult.COLUMNS) and len(df) == n
    ds = r.to_xarray()
    assert ds["amplitude"].attrs["units"] == "m" and ds.attrs["model"] == name
    assert ds.attrs["free_amplitude [m]"] == 1e-8
    assert r.version


def test_unknown_model_and_option():
    with pytest.raises(ValueError, match="model"):
        simulate(GrowthParameters(), "nope")
    with pytest.raises(ValueError, match="reading"):
        simulate(GrowthParameters(), "kv", reading="elapsed")
    with pytest.raises(ValueError, match="reading"):
        simulate(GrowthParameters(), "map", reading="nope")


def test_cli_choices_come_from_the_registry():
    from tapgrowth.cli.simulate import simulate as cmd

    opt = next(p for p in cmd.params if p.name == "model")
    assert sorted(opt.type.choices) == sorted(MODELS)


def test_plot(tmp_path):
    r = simulate(GrowthParameters(), "kv")
    ax = r.plot()
    assert ax.get_xlabel().startswith("piezo")
    ax.figure.savefig(tmp_path / "x.png")
    assert (tmp_path / "x.png").stat().st_size > 1000
