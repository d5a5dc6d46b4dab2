"""Serialize a component state (a dict of float arrays and one JSON text) to bytes and back.

The format is numpy's ``.npz`` (a zip of ``.npy`` arrays) read with
``allow_pickle=False``: a serialized FMU state from a file can never execute
code, unlike a pickle.  A format tag guards against foreign bytes.
"""
from __future__ import annotations

import io
import json
import zipfile

import numpy as np

FORMAT = "skisnow-fmu-state-1"


def state_to_bytes(state: dict) -> bytes:
    """``state`` maps names to numpy arrays, floats, or JSON-able objects (stored as JSON text)."""
    arrays = {"__format__": np.array(FORMAT)}
    for key, value in state.items():
        if isinstance(value, np.ndarray) and value.dtype.kind in "fiub":
            arrays[key] = value
        elif isinstance(value, (float, int)) and not isinstance(value, bool):
            arrays[key] = np.array(value, dtype=float)
        else:
            arrays["json:" + key] = np.array(json.dumps(value))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def state_from_bytes(data: bytes) -> dict:
    """Inverse of ``state_to_bytes``; raises ``ValueError`` on bytes it did not write."""
    try:
        npz = np.load(io.BytesIO(bytes(data)), allow_pickle=False)
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        raise ValueError(f"these bytes are not a serialized skisnow FMU state: {exc}") from None
    if not isinstance(npz, np.lib.npyio.NpzFile):
        raise ValueError("these bytes are not a serialized skisnow FMU state (a bare array)")
    with npz:
        if "__format__" not in npz.files or str(npz["__format__"]) != FORMAT:
            raise ValueError(f"these bytes are not a serialized skisnow FMU state ({FORMAT})")
        state = {}
        for key in npz.files:
            if key == "__format__":
                continue
            if key.startswith("json:"):
                state[key[5:]] = json.loads(str(npz[key]))
            else:
                state[key] = np.array(npz[key])
        return state
