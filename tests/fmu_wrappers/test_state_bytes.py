"""fmu_wrappers/state_bytes.py: exact round trip, no pickle, foreign bytes refused."""
import pickle

import numpy as np
import pytest

from fmu_wrappers.state_bytes import state_from_bytes, state_to_bytes


def test_round_trip_is_exact():
    state = {"values": {"a": 0.1, "b": "text", "c": True, "d": float("nan")}, "time": 1.0 / 3.0,
             "model.q": np.array([np.pi, -1e-300, 1e300]), "model.flags": np.array([1, 2], dtype=np.int64)}
    back = state_from_bytes(state_to_bytes(state))
    assert back["time"] == state["time"]
    assert np.array_equal(back["model.q"], state["model.q"])
    assert back["model.flags"].dtype == np.int64
    assert back["values"]["b"] == "text" and back["values"]["c"] is True and np.isnan(back["values"]["d"])


def test_foreign_bytes_are_refused():
    with pytest.raises(ValueError, match="not a serialized skisnow FMU state"):
        state_from_bytes(b"garbage")
    with pytest.raises(ValueError, match="not a serialized skisnow FMU state"):
        state_from_bytes(pickle.dumps({"values": {}}))
