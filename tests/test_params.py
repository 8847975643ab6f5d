"""Parameter dataclasses: defaults from the paper, validation, units in metadata."""

from __future__ import annotations

import dataclasses

import pytest

from tapgrowth.params import Cantilever, Experiment, GrowthParameters, Polymer, Tip, describe


def test_every_field_documents_its_unit():
    for cls in (Cantilever, Tip, Polymer, Experiment):
        for f in dataclasses.fields(cls):
            assert "unit" in f.metadata and f.metadata["doc"], (cls, f.name)


@pytest.mark.parametrize(
    "cls,name,value",
    [
        (Cantilever, "quality_factor", 0.1),
        (Cantilever, "drive_frequency", -1.0),
        (Tip, "cutoff_distance", 0.0),
        (Polymer, "relaxation_time", float("nan")),
        (Experiment, "free_amplitude", -1e-9),
        (Polymer, "j0_fext", -1e-9),
    ],
)
def test_invalid_values_name_parameter_value_and_range(cls, name, value):
    with pytest.raises(ValueError) as e:
        cls(**{name: value})
    msg = str(e.value)
    assert name in msg and "allowed" in msg


def test_defaults_are_the_papers():
    p = GrowthParameters()
    assert p.cantilever.resonance_frequency == 293.23e3 and p.cantilever.quality_factor == 450
    assert p.cantilever.drive_frequency == 292.57e3
    assert p.tip.contact_distance == 0.165e-9 and p.tip.cutoff_distance == 3e-9
    assert p.polymer.j0_fext == 15e-9 and p.polymer.relaxation_time == 143e-6
    assert p.experiment.free_amplitude == 10e-9 and p.experiment.piezo_velocity == 400e-9
    assert p.experiment.max_duration() == pytest.approx(20e-9 / 400e-9)


def test_replace_and_flat():
    p = GrowthParameters().replace(free_amplitude=8e-9, cutoff_distance=4e-9)
    assert p.experiment.free_amplitude == 8e-9 and p.tip.cutoff_distance == 4e-9
    assert p.flat()["free_amplitude"] == 8e-9
    with pytest.raises(ValueError, match="unknown parameter"):
        p.replace(nonsense=1.0)
    assert describe(p)["relaxation_time"]["unit"] == "s"


def test_polymer_from_compliance():
    pol = Polymer.from_compliance(5.0, 2e-9, 1e-4)
    assert pol.j0_fext == pytest.approx(1e-8)
    assert pol.compliance_for(Tip()) == 5.0
    assert Polymer().compliance_for(Tip()) == pytest.approx(15e-9 / Tip().force_at_contact)


def test_zero_velocity_needs_duration():
    with pytest.raises(ValueError, match="duration"):
        Experiment(piezo_velocity=0.0).max_duration()
