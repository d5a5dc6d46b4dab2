import numpy as np
import pytest

from analysis.cases import CaseError, read_table


def write(tmp_path, text, name="t.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_columns_after_comments_and_ignores_extra(tmp_path):
    p = write(tmp_path, "# a comment\n# another\nx,z,extra\n0,1.5,a\n2,3e-1,b\n")
    t = read_table(p, ["x", "z"])
    assert np.allclose(t["x"], [0, 2]) and np.allclose(t["z"], [1.5, 0.3])
    assert "extra" not in t
    assert t.line_of(1) == 5


@pytest.mark.parametrize("text, line, column, words", [
    ("x,z\n0,1\n1,nan\n", 3, "z", "not a finite number"),
    ("x,z\n0,1\n1,abc\n", 3, "z", "'abc'"),
    ("x,z\n0,1\n1,\n", 3, "z", "empty cell"),
    ("x,z\n0,1\n0,2\n", 3, "x", "strictly increasing"),
])
def test_bad_cells_name_file_line_and_column(tmp_path, text, line, column, words):
    p = write(tmp_path, text)
    with pytest.raises(CaseError) as info:
        read_table(p, ["x", "z"], strictly_increasing=["x"])
    err = info.value
    assert err.line == line and err.column == column
    assert str(p) in str(err) and f"line {line}" in str(err) and words in str(err)


def test_missing_column_and_too_few_rows(tmp_path):
    p = write(tmp_path, "x,y\n0,1\n")
    with pytest.raises(CaseError, match=r"missing required column\(s\) \['z'\]"):
        read_table(p, ["x", "z"])
    with pytest.raises(CaseError, match="at least 2 data row"):
        read_table(p, ["x", "y"], min_rows=2)


def test_grouped_monotonic_and_types(tmp_path):
    p = write(tmp_path, "run,x\n1,0\n1,1\n2,-5\n2,-4\n")
    t = read_table(p, ["run", "x"], types={"run": "int"}, increasing=["x"], group_by="run")
    assert t["run"].dtype.kind == "i"
    p2 = write(tmp_path, "run,x\n1.5,0\n", "b.csv")
    with pytest.raises(CaseError, match="whole number"):
        read_table(p2, ["run", "x"], types={"run": "int"})
