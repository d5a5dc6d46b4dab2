"""The dlt case kind: round trip and bad input, each named by frame, camera, ids and file line;
the rest of the recording is still processed and the gap reported."""
import numpy as np
import pytest

from analysis.cases import CaseError
from analysis.dlt import rig
from analysis.dlt.case_io import read_calibration_table, read_dlt_case, write_calibration_table
from analysis.dlt.calibrator import Calibrator
from analysis.dlt.reconstructor import Reconstructor
from analysis.dlt.report import analyse


@pytest.fixture(scope="module")
def recording():
    return rig.make_recording(rig.grid_field(), n_frames=12, noise_px=0.3, check_ids=["G23"], seed=1)


def write(tmp_path, rec, edit=None, name="case"):
    folder = rec.to_case(tmp_path / name)
    if edit:
        edit(folder)
    return folder


def edit_lines(path, fn):
    lines = path.read_text().splitlines()
    path.write_text("\n".join(fn(lines)) + "\n")


def header_index(lines):
    return next(i for i, l in enumerate(lines) if not l.startswith("#"))


def test_round_trip(tmp_path, recording):
    case = read_dlt_case(write(tmp_path, recording))
    obs = case.observations
    assert case.issues == [] and case.frame_rate == recording.fps and case.sigma_px == 0.3
    assert len(obs) == len(recording.images["frame"]) and obs.cameras == ["cam1", "cam2"]
    roles = {obs.ids[i]: r for i, r in enumerate(obs.role)}
    assert roles["G23"] == 2 and roles["G01"] == 1 and roles["hip"] == 0
    assert obs.line.min() > 0


def test_nan_and_duplicate_image_points(tmp_path, recording):
    def edit(folder):
        def f(lines):
            h = header_index(lines)
            row = lines[h + 1].split(",")            # frame 0, cam1, first id
            lines[h + 2] = ",".join(lines[h + 2].split(",")[:3] + ["nan", "nan"])
            lines.append(",".join(row))              # the same point digitized again
            return lines
        edit_lines(folder / "images.csv", f)
    case = read_dlt_case(write(tmp_path, recording, edit))
    kinds = {i.kind: i for i in case.issues}
    assert kinds["nan"].frame == 0 and kinds["nan"].camera == "cam1" and "line" in kinds["nan"].message
    dup = kinds["duplicate"]
    assert dup.frame == 0 and dup.camera == "cam1" and len(dup.ids) == 1 and dup.ids[0] in dup.message
    assert "all copies are ignored" in dup.message
    n = len(recording.images["frame"])
    assert len(case.observations) == n - 2           # the NaN row and both copies dropped
    report = analyse(case.observations, case_issues=case.issues)
    assert report.reconstruction.ok().sum() > 0      # the rest is processed


def test_conflicting_survey_and_control_check_overlap(tmp_path, recording):
    def edit(folder):
        p = folder / "control.csv"
        lines = p.read_text().splitlines()
        h = header_index(lines)
        first = lines[h + 1].split(",")
        lines.append(",".join([first[0], "99.0", first[2], first[3]]))      # G01 again, elsewhere
        g23 = [l for l in (folder / "check.csv").read_text().splitlines() if l.startswith("G23")][0]
        lines.append(g23)                                                    # a checkpoint as control
        p.write_text("\n".join(lines) + "\n")
    case = read_dlt_case(write(tmp_path, recording, edit))
    msgs = " | ".join(i.message for i in case.issues)
    assert "control point G01 is listed 2 times with different coordinates" in msgs and "not used" in msgs
    assert "G23" in msgs and "checkpoints only" in msgs
    obs = case.observations
    assert obs.role[obs.ids.index("G01")] == 0       # G01 becomes a landmark (reconstructed, not used)
    assert obs.role[obs.ids.index("G23")] == 2


def test_unknown_camera(tmp_path, recording):
    def edit(folder):
        edit_lines(folder / "images.csv", lambda L: L + [L[-1].replace("cam2", "cam9")])
    folder = write(tmp_path, recording, edit)
    case = read_dlt_case(folder, cameras=["cam1", "cam2"])
    issue = [i for i in case.issues if i.kind == "unknown_camera"][0]
    assert issue.camera == "cam9" and "ignored" in issue.message
    assert "cam9" not in case.observations.cameras


def test_point_seen_by_one_camera_and_too_few_control_points(tmp_path, recording):
    case = read_dlt_case(write(tmp_path, recording))
    obs = case.observations
    role = obs.role[obs.point]
    drop = (obs.frame == 3) & (obs.camera == 1) & (np.array(obs.ids, dtype=object)[obs.point] == "hip")
    ctrl = np.flatnonzero((obs.frame == 5) & (obs.camera == 0) & (role == 1))
    drop[ctrl[:6]] = True                                   # frame 5, cam1 keeps 4 control points
    report = analyse(obs.select(~drop))
    single = [i for i in report.issues if i.kind == "single_camera" and i.frame == 3]
    assert single and "hip" in single[0].ids and "cam1" in single[0].message
    few = [i for i in report.issues if i.kind == "too_few_control_points"]
    assert len(few) == 1 and few[0].frame == 5 and few[0].camera == "cam1" and "only 4" in few[0].message
    nocal = [i for i in report.issues if i.kind == "no_calibration"]
    assert nocal and nocal[0].frame == 5 and nocal[0].camera == "cam1"
    pts = report.reconstruction.points
    ok = report.reconstruction.ok()
    assert not np.any(ok & (pts["frame"] == 5)) and np.any(ok & (pts["frame"] == 6))


def test_unknown_frame_with_a_given_calibration(tmp_path, recording):
    case = read_dlt_case(write(tmp_path, recording))
    obs = case.observations
    cal = Calibrator().fit(obs.select(obs.frame < 10))
    path = write_calibration_table(tmp_path / "cal.csv", cal)
    table = read_calibration_table(path)
    assert np.allclose(table.b, cal.b, equal_nan=True)
    rec = Reconstructor().reconstruct(obs, table)
    unknown = [i for i in rec.issues if i.kind == "unknown_frame"]
    assert {i.frame for i in unknown} == {10, 11} and all(i.camera in ("cam1", "cam2") for i in unknown)
    assert rec.ok().sum() > 0


def test_wrong_kind_and_missing_columns(tmp_path, recording):
    folder = write(tmp_path, recording)
    toml = folder / "case.toml"
    toml.write_text(toml.read_text().replace('experiment = "dlt"', 'experiment = "traverse"'))
    with pytest.raises(CaseError):
        read_dlt_case(folder)
    folder = write(tmp_path, recording, name="c2")
    edit_lines(folder / "images.csv", lambda L: [l.replace("frame,camera", "frm,camera") for l in L])
    with pytest.raises(CaseError, match="missing required column"):
        read_dlt_case(folder)
    folder = write(tmp_path, recording, name="c3")
    edit_lines(folder / "images.csv", lambda L: L[:-1] + [",".join(L[-1].split(",")[:3] + ["inf", "1"])])
    with pytest.raises(CaseError, match="line"):
        read_dlt_case(folder)


def test_bundled_demo_case():
    """analysis/dlt/data/demo (skisnow dlt synth ... --frames 60 --noise 0.5 --seed 0)."""
    from pathlib import Path

    import analysis.dlt as dlt
    folder = Path(dlt.__file__).parent / "data" / "demo"
    size = sum(p.stat().st_size for p in folder.iterdir())
    assert size < 200_000
    case = read_dlt_case(folder)
    report = analyse(case.observations, frame_rate=case.frame_rate, case_issues=case.issues)
    chk = report.reconstruction.check[0]
    assert chk["id"] == "G23" and chk["n_frames"] > 20 and chk["error"] < 0.02
    assert abs(report.calibration.control_rms_px - 0.5 * np.sqrt(9 / 20)) < 0.05
