"""The friction intervals' Monte-Carlo coverage runs unchanged on the sweep's Dask executor."""
import numpy as np
import pytest

from analysis.pointmass.coverage import straight_run_coverage
from analysis.studies import ClusterMap, ExecutorError


def test_coverage_on_the_cluster_equals_the_serial_run(client):
    serial = straight_run_coverage(4, seed=3, warm_start=True)
    with ClusterMap(client) as cluster_map:
        parallel = straight_run_coverage(4, seed=3, warm_start=True, map=cluster_map)
    assert serial.ci90 == parallel.ci90
    for name in serial.estimates:
        assert np.array_equal(serial.estimates[name], parallel.estimates[name])


def test_cluster_map_outside_its_context_is_an_error():
    with pytest.raises(ExecutorError, match="inside 'with ClusterMap"):
        ClusterMap()(abs, [1, 2])
