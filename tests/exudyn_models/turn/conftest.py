import pytest


@pytest.fixture(scope="module")
def client():
    """A distributed.Client of a two-worker LocalCluster."""
    from analysis.studies import connect

    with connect(workers=2) as c:
        yield c
