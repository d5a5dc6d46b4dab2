"""Case schemas are registered by their domains: analysis.cases holds none of its own, finds
them through the skisnow.case_kinds entry points, and reading a case imports only its kind's
schema (a ski_load case does not start Exudyn)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.cases import KINDS, REQUIRED, CaseError, KindSpec, TableSpec, load_case, register_kind, write_case
from analysis.cases.schema import unregister_kind
from analysis.plugins import checkout_entry_points

ROOT = Path(__file__).resolve().parents[3]
SCHEMAS = {"straight_run": "analysis.pointmass.schema", "traverse": "analysis.pointmass.schema",
           "turn_track": "analysis.track.schema", "dlt": "analysis.dlt.schema",
           "ski_load": "exudyn_models.ski_load.schema"}


def test_each_kind_is_registered_by_the_schema_module_beside_its_experiment():
    declared = {ep.name: ep.value for ep in checkout_entry_points("skisnow.case_kinds")}
    assert declared == SCHEMAS
    experiments = {ep.name: ep.value for ep in checkout_entry_points("skisnow.experiments")}
    for kind, module in SCHEMAS.items():
        assert module.rsplit(".", 1)[0] == experiments[kind].rsplit(".", 1)[0]   # same package
        assert isinstance(KINDS[kind], KindSpec)
    assert sorted(KINDS) == sorted(SCHEMAS)
    for module in ("case", "schema", "plausibility"):   # no kind is spelled out in analysis.cases
        source = (ROOT / f"analysis/cases/{module}.py").read_text(encoding="utf-8")
        assert not [kind for kind in SCHEMAS if f'"{kind}"' in source], module


PROBE = r"""
import json, sys
from analysis.cases import load_case
case = load_case(sys.argv[1])
print(json.dumps({"kind": case.experiment, "exudyn": "exudyn" in sys.modules,
                  "experiment": "exudyn_models.ski_load.experiment" in sys.modules}))
"""


def test_reading_a_ski_load_case_does_not_import_exudyn(tmp_path):
    n = 9
    x = [-0.8 + 0.2 * i for i in range(n)]
    ski = {"x": x, "half_width": [0.035] * n, "thickness": [0.012] * n, "camber": [0.0] * n,
           "EI": [60.0] * n, "GJ": [40.0] * n, "line_density": [0.9] * n}
    folder = write_case(tmp_path / "press", "ski_load",
                        {"ski": ski, "loads": {"load": [1], "Fz": [800.0], "Mx": [0.0], "My": [0.0]},
                         "penetration": {"load": [1, 1], "x": [-0.2, 0.2], "e": [0.004, 0.004]}},
                        known={"edge_deg": 0.0}, noise={"sigma_e": 1e-4})
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", PROBE, str(folder)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout.strip().splitlines()[-1])
    assert found == {"kind": "ski_load", "exudyn": False, "experiment": False}


@pytest.fixture
def own_kind():
    spec = KindSpec(known={"mass": REQUIRED, "slope_deg": 0.0},
                    data={"log": TableSpec(("t", "v"), strictly_increasing=("t",))}, noise=("sigma_v",))
    register_kind("sled_log", spec)
    yield spec
    unregister_kind("sled_log")


def test_a_kind_registered_elsewhere_is_read_by_load_case(tmp_path, own_kind):
    folder = write_case(tmp_path / "log", "sled_log", {"log": {"t": [0.0, 1.0, 2.0], "v": [1.0, 1.5, 2.1]}},
                        known={"mass": 80.0}, noise={"sigma_v": 0.1})
    case = load_case(folder)
    assert case.known == {"mass": 80.0, "slope_deg": 0.0} and case.noise == {"sigma_v": 0.1}
    assert list(case.table("log")["v"]) == [1.0, 1.5, 2.1]
    assert "sled_log" in KINDS
    with pytest.raises(ValueError, match="already registered"):
        register_kind("sled_log", KindSpec(known={}, data={}, noise=()))


def test_an_unknown_kind_names_the_registered_ones(tmp_path):
    folder = tmp_path / "odd"
    folder.mkdir()
    (folder / "case.toml").write_text('experiment = "sled_log"\n', encoding="utf-8")
    with pytest.raises(CaseError, match=r"unknown experiment 'sled_log'; known kinds: \['dlt', 'ski_load'"):
        load_case(folder)
