"""A Ski from a layer description plus planform (the second way to get stiffness)."""
import numpy as np
import pytest

from exudyn_models.ski import Ski, ski_from_summary
from exudyn_models.ski.cross_section import Layer, Material, section, ski_from_layers
from exudyn_models.ski.presets import example_layers, ski_A

PLANFORM = dict(contact_length=1.60, length=1.79, tail_width=0.100, waist_width=0.064, shovel_width=0.110)


def test_from_a_planform_dict():
    ski = ski_from_layers(example_layers(), PLANFORM, name="layered")
    assert isinstance(ski, Ski) and ski.name == "layered"
    assert ski.sidecut_depth == pytest.approx(0.0205, abs=2e-5)     # geometry from the planform
    for i in (0, len(ski.x) // 2, len(ski.x) - 1):
        s = section(example_layers(), ski.half_width[i], ski.x[i])
        assert ski.EI[i] == pytest.approx(s.EI) and ski.GJ[i] == pytest.approx(s.GJ)
        assert ski.thickness[i] == pytest.approx(s.thickness)
        assert ski.line_density[i] == pytest.approx(s.mass_per_length)
    assert ski.mass == pytest.approx(np.trapezoid(ski.line_density, ski.x))
    assert 1.0 < ski.mass < 3.0                   # a ski without binding
    assert abs(ski.x[np.argmax(ski.EI)]) < 0.05   # thickest core under the binding
    assert "layered cross-section" in ski.notes[-1]


def test_from_a_ski_keeps_its_geometry():
    base = ski_A()
    ski = ski_from_layers(example_layers(), base)
    assert np.array_equal(ski.x, base.x) and np.array_equal(ski.half_width, base.half_width)
    assert np.array_equal(ski.camber, base.camber)
    assert not np.allclose(ski.EI, base.EI)


def test_homogeneous_layer_gives_the_closed_form_along_the_ski():
    wood = Material("wood", E=10e9, G=0.7e9, density=550.0)
    ski = ski_from_layers([Layer(wood, lambda x: 0.01 + 0.005 * np.cos(np.asarray(x)))], PLANFORM)
    d = 0.01 + 0.005 * np.cos(ski.x)
    assert ski.EI == pytest.approx(wood.E * 2 * ski.half_width * d ** 3 / 12, rel=1e-12)
    assert ski.line_density == pytest.approx(wood.density * 2 * ski.half_width * d, rel=1e-12)


def test_planform_must_not_set_what_the_layers_give():
    with pytest.raises(ValueError, match=r"must not set \['EI', 'mass'\]"):
        ski_from_layers(example_layers(), dict(PLANFORM, EI=300.0, mass=3.0))


def test_a_placeholder_free_summary_still_works():
    geometry = ski_from_summary(**PLANFORM, EI=1.0, mass=1.0)
    assert ski_from_layers(example_layers(), geometry).mass == pytest.approx(
        ski_from_layers(example_layers(), PLANFORM).mass)


def test_thickness_profiles_see_the_whole_station_array():
    """Profiles may scale by the ski's ends (like the presets' thickness): they are
    evaluated once on all stations, not one station at a time."""
    wood = Material("wood", E=10e9, G=0.7e9, density=550.0)
    ski = ski_from_layers([Layer(wood, lambda x: 0.008 + 0.008 * (1 - (np.asarray(x) / np.asarray(x)[-1]) ** 2))],
                          PLANFORM)
    i0 = int(np.argmin(np.abs(ski.x)))
    assert ski.thickness[i0] == pytest.approx(0.016, rel=1e-3)
    assert ski.thickness[-1] == pytest.approx(0.008)
