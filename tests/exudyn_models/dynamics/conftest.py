"""Fixtures of the dynamics tests (the helpers live in dynamics_cases.py)."""
import pytest
from dynamics_cases import K_SOFT, driven

from exudyn_models.snow import HypoplasticSnow


@pytest.fixture
def settled_ski():
    ski = driven(HypoplasticSnow(K_SOFT))
    ski.settle(700.0)
    return ski
