"""Sweep configs: units, ranges, lists, the hash, one-line errors naming the key."""

from __future__ import annotations

import numpy as np
import pytest

from tapgrowth.sweep import ConfigError, load_config, parse_config

BASE = """
model = "kv"
[fixed]
piezo_velocity = "400nm/s"
relaxation_time = "143us"
[axes]
free_amplitude = {start = "8nm", stop = "30nm", num = 12}
j0_fext = ["5nm", "15 nm", 4e-8]
"""


def test_units_and_ranges() -> None:
    cfg = parse_config(BASE)
    assert cfg.model == "kv"
    assert cfg.fixed == {"piezo_velocity": pytest.approx(4e-7), "relaxation_time": 1.43e-4}
    fa, j = cfg.axes
    assert fa.name == "free_amplitude" and fa.unit == "m"
    np.testing.assert_allclose(fa.values, np.linspace(8e-9, 30e-9, 12), rtol=1e-15)
    assert j.values == pytest.approx((5e-9, 15e-9, 4e-8), rel=1e-15)
    assert cfg.shape == (12, 3) and cfg.size == 36


def test_log_and_step_ranges() -> None:
    cfg = parse_config("""
model = "map"
[axes]
j0_fext = {start = "1nm", stop = "100nm", num = 3, log = true}
cutoff_distance = {start = "1nm", stop = "2nm", step = "0.25nm"}
relaxation_time = {start = "100us", stop = "50us", step = "-25us"}
""")
    j, dc, tau = cfg.axes
    assert j.values == pytest.approx((1e-9, 1e-8, 1e-7), rel=1e-12)
    assert dc.values == pytest.approx((1e-9, 1.25e-9, 1.5e-9, 1.75e-9, 2e-9), rel=1e-12)
    assert tau.values == pytest.approx((1e-4, 7.5e-5, 5e-5), rel=1e-12)


def test_other_spellings_give_same_values_and_hash() -> None:
    """The hash is of the exact SI floats: the same values written otherwise keep it."""
    a = parse_config(BASE)
    b = parse_config(
        BASE.replace('"400nm/s"', "4e-7")
        .replace('"143us"', '"143 us"')
        .replace('"15 nm"', "1.5e-8")
    )
    assert a.fixed == b.fixed and a.axes == b.axes
    assert a.config_hash == b.config_hash
    # another unit: the same quantity within rounding
    c = parse_config(BASE.replace('"400nm/s"', '"0.4um/s"'))
    assert c.fixed["piezo_velocity"] == pytest.approx(a.fixed["piezo_velocity"], rel=1e-15)


def test_hash_changes_with_content() -> None:
    a = parse_config(BASE)
    assert parse_config(BASE.replace("num = 12", "num = 13")).config_hash != a.config_hash
    assert parse_config(BASE.replace('"143us"', '"144us"')).config_hash != a.config_hash
    assert parse_config(BASE.replace('"kv"', '"map"')).config_hash != a.config_hash
    opts = BASE.replace("[fixed]", '[options]\nstatic_force = "exact"\n[fixed]')
    assert parse_config(opts).config_hash != a.config_hash
    # formatting only: comments and spacing keep it
    assert parse_config("# a comment\n" + BASE.replace(" = ", "=")).config_hash == a.config_hash


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('model = "kv"\n[axes]\nfree_amplitude = ["10 zorks"]', "axes.free_amplitude[0]"),
        ('model = "kv"\n[axes]\nfree_amplitude = ["10 s"]', "axes.free_amplitude[0]"),
        ('model = "kv"\n[axes]\nfree_amplitud = ["10nm"]', "did you mean 'free_amplitude'"),
        ('model = "kv"\n[axes]\nfree_amplitude = "10nm"', "single value belongs in [fixed]"),
        ('model = "kv"\n[axes]\nfree_amplitude = []', "axes.free_amplitude: empty list"),
        (
            'model = "kv"\n[axes]\nfree_amplitude = {start = "1nm", stop = "2nm"}',
            "exactly one of num and step",
        ),
        (
            'model = "kv"\n[axes]\nfree_amplitude = {start = "1nm", stop = "2nm", num = 0}',
            "axes.free_amplitude.num",
        ),
        (
            'model = "kv"\n[axes]\nfree_amplitude = {start = "0nm", stop = "2nm", num = 3, '
            "log = true}",
            "log range needs start > 0",
        ),
        ('model = "kv"\n[axes]\nfree_amplitude = {stop = "2nm", num = 3}', "needs 'start'"),
        (
            'model = "kv"\n[axes]\nfree_amplitude = {start = "1nm", stop = "2nm", num = 2, x = 1}',
            "axes.free_amplitude.x",
        ),
        ('model = "kv"\n[axes]\nfree_amplitude = ["1nm", "1nm"]', "duplicate values"),
        (
            'model = "kv"\n[fixed]\nfree_amplitude = "1nm"\n[axes]\nfree_amplitude = ["2nm"]',
            "either fixed or an axis",
        ),
        (
            'model = "kv"\n[fixed]\nfree_amplitude = "-1nm"\n[axes]\nj0_fext = ["2nm"]',
            "fixed: free_amplitude = -1e-09 m is out of range",
        ),
        ('model = "nope"\n[axes]\nfree_amplitude = ["2nm"]', "model = 'nope'"),
        ('[axes]\nfree_amplitude = ["2nm"]', "model: missing"),
        ('model = "kv"', "axes: missing or empty"),
        ('model = "kv"\naxis = 1\n[axes]\nfree_amplitude = ["2nm"]', "unknown key 'axis'"),
        (
            'model = "kv"\n[options]\nreading = "elapsed"\n[axes]\nfree_amplitude = ["2nm"]',
            "options.reading: model 'kv' takes no option",
        ),
        (
            'model = "map"\n[options]\nreading = "printed"\n[axes]\nfree_amplitude = ["2nm"]',
            "options.reading = 'printed'",
        ),
        ('model = "kv"\n[axes\nfree_amplitude = ["2nm"]', "not valid TOML"),
        ('model = "kv"\n[axes]\nfree_amplitude = [true]', "axes.free_amplitude[0]"),
    ],
)
def test_errors_name_the_key(text: str, fragment: str) -> None:
    with pytest.raises(ConfigError) as info:
        parse_config(text, source="c.toml")
    msg = str(info.value)
    assert fragment in msg
    assert msg.startswith("c.toml: ")
    assert "\n" not in msg


def test_load_config_file_errors(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ConfigError, match="no such file"):
        load_config(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_config(tmp_path)
    p = tmp_path / "c.toml"
    p.write_text(BASE)
    cfg = load_config(p)
    assert cfg.text == BASE and cfg.source == str(p)


def test_user_adapter_by_import_path() -> None:
    cfg = parse_config('model = "sweep_helpers:TOY"\n[axes]\na = ["1nm", "2nm"]\nb = [3]')
    assert cfg.adapter.name == "toy"
    assert cfg.axes[0].values == pytest.approx((1e-9, 2e-9))
    with pytest.raises(ConfigError, match="cannot import"):
        parse_config('model = "no_such_module_xyz:TOY"\n[axes]\na = [1]')


def test_shipped_example_config_parses() -> None:
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "docs" / "examples" / "sweep_collapse.toml"
    cfg = load_config(path)
    assert cfg.model == "kv" and cfg.shape == (25, 20)
    assert [a.name for a in cfg.axes] == ["free_amplitude", "j0_fext"]


def test_hash_of_a_config_without_files_is_the_documented_canonical_json() -> None:
    """The hash is SHA-256 of the canonical JSON (compact, sorted keys) written out here by
    hand; a config naming no file has no ``files`` entry, so its hash (and every sweep store
    made before file contents were hashed) is unchanged."""
    import hashlib
    import json

    cfg = parse_config(BASE)
    assert cfg.files == {}
    by_hand = {
        "model": "kv",
        "options": {},
        "fixed": {"piezo_velocity": repr(4e-7), "relaxation_time": repr(1.43e-4)},
        "axes": [
            ["free_amplitude", [repr(float(v)) for v in np.linspace(8e-9, 30e-9, 12)]],
            ["j0_fext", [repr(5e-9), repr(1.5e-8), repr(4e-8)]],
        ],
    }
    text = json.dumps(by_hand, sort_keys=True, separators=(",", ":"))
    assert cfg.config_hash == hashlib.sha256(text.encode()).hexdigest()


SPECTRUM_SWEEP = """
model = "kv"
[options]
prony = "{path}"
equilibrium_modulus = "0.1MPa"
[axes]
j0_fext = ["12nm"]
"""


@pytest.mark.parametrize("model", ["kv", "dynamics"])
def test_hash_covers_the_content_of_a_file_an_option_names(tmp_path, model) -> None:  # type: ignore[no-untyped-def]
    """Same file content: same hash wherever the config is parsed; one byte changed in the
    spectrum file: another hash (a resumed sweep must not mix the two)."""
    import hashlib
    import shutil
    from pathlib import Path

    pib = Path(__file__).parents[1] / "data" / "prony" / "PIB.txt"
    path = tmp_path / "spectrum.txt"
    shutil.copy(pib, path)
    text = SPECTRUM_SWEEP.format(path=path.as_posix())
    if model == "dynamics":
        text = (
            f'model = "dynamics"\n[options]\nsurface = "generalized-maxwell"\n'
            f'prony = "{path.as_posix()}"\n[axes]\nfree_amplitude = ["10nm"]\n'
        )
    a = parse_config(text)
    assert dict(a.files) == {"prony": hashlib.sha256(pib.read_bytes()).hexdigest()}
    assert a.canonical()["files"] == dict(a.files)
    assert parse_config(text).config_hash == a.config_hash
    data = path.read_bytes()
    assert data.count(b"110e+06") == 1
    path.write_bytes(data.replace(b"110e+06", b"111e+06"))  # the same double: bytes count
    b = parse_config(text)
    assert b.options == a.options and b.config_hash != a.config_hash
