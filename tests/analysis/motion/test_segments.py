"""Linked-segment model structure and its bad inputs."""
import numpy as np
import pytest

from analysis.cases import write_table
from analysis.motion.segments import (SKIER_SEGMENTS, Joint, LinkedSegments, Segment, SegmentInertia,
                                      planar_skier, read_inertial_parameters, rotate)


def _params():
    return {s: SegmentInertia(5.0, 0.1, 0.4, 0.2) for s in SKIER_SEGMENTS}


def _point(model, y, seg, name):
    i = model.index(seg)
    return y[3 * i:3 * i + 2] + np.array(rotate(y[3 * i + 2], *model.segment(seg).point(name)))


def test_hinges_coincide_in_world_coordinates():
    """Placing every segment from its parent (tree walk) satisfies all hinge constraints."""
    model = planar_skier(_params())
    rng = np.random.default_rng(0)
    y = np.zeros(3 * len(model.segments))
    for name in model.order():
        i = model.index(name)
        y[3 * i + 2] = rng.uniform(-1, 1)
        j = model.parent_joint(name)
        if j is not None:
            y[3 * i:3 * i + 2] += _point(model, y, j.parent, j.point) - _point(model, y, name, j.point)
    for j in model.joints:
        assert np.allclose(_point(model, y, j.parent, j.point), _point(model, y, j.child, j.point))
    assert model.subtree("thigh") == ["thigh", "lower_trunk", "upper_trunk", "head", "upper_arm", "forearm"]


def test_zero_length_segment_is_named():
    p = _params()
    p["shank"] = SegmentInertia(5.0, 0.1, 0.0, 0.0)
    with pytest.raises(ValueError, match="segment 'shank' has zero length"):
        planar_skier(p)
    with pytest.raises(ValueError, match="segment 'bar' has zero length"):
        Segment("bar", 1.0, 0.1, {"a": (0.0, 0.1), "b": (0.0, 0.1)}, ("a", "b"))


def test_structure_errors():
    a = Segment("a", 1.0, 0.1, {"p": (0.0, -0.2), "q": (0.0, 0.2)}, ("p", "q"))
    b = Segment("b", 1.0, 0.1, {"q": (0.0, -0.2), "r": (0.0, 0.2)}, ("q", "r"))
    with pytest.raises(ValueError, match="not connected to the root"):
        LinkedSegments([a, b], [], root="a")
    with pytest.raises(ValueError, match="has no point 'r'"):
        LinkedSegments([a, b], [Joint("a", "b", "r")], root="a")
    LinkedSegments([a, b], [Joint("a", "b", "q")], root="a")


def test_inertial_parameters_csv(tmp_path):
    rows = {"segment": list(SKIER_SEGMENTS), "mass": [5.0] * 8, "inertia": [0.1] * 8,
            "length": [0.4] * 8, "com_from_upper": [0.2] * 8}
    rows["length"][2] = 0.0
    path = write_table(tmp_path / "inertia.csv", rows)
    with pytest.raises(ValueError, match=r"inertia.csv, line 4, column 'length': segment 'thigh' has zero length"):
        read_inertial_parameters(path)
