"""Build every FMU once per test session (FMI 2.0 and 3.0) into a temporary folder."""
import pytest

from fmu_wrappers.build import build_all
from fmu_wrappers.catalog import CATALOG


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("fmus")
    build_all(out, fmi_versions=(2, 3))
    return out


@pytest.fixture(scope="session")
def fmus(fmu_dir):
    """name -> path of the FMI 2.0 FMU."""
    return {name: fmu_dir / f"{spec.model_identifier(2)}.fmu" for name, spec in CATALOG.items()}


@pytest.fixture(scope="session")
def fmus3(fmu_dir):
    """name -> path of the FMI 3.0 FMU."""
    return {name: fmu_dir / f"{spec.model_identifier(3)}.fmu" for name, spec in CATALOG.items()}
