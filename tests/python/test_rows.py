"""chute_tools.rows: table cells, sweep tables, angle folders and the bulk KE of Fig. 1."""
import math

import pytest

from chute_tools.cli import ToolError
from chute_tools.rows import angle_folder, bulk_ke, num, read_table


@pytest.mark.parametrize("cell, value", [("1.5", 1.5), ("-2e-3", -0.002), (" 7 ", 7.0), (3, 3.0)])
def test_num_reads_numbers(cell, value):
    assert num(cell) == value


@pytest.mark.parametrize("cell", ["", "nan", None, "flowing"])
def test_num_is_nan_for_empty_and_other_cells(cell):
    assert math.isnan(num(cell))


def test_read_table_passes_over_definition_lines(tmp_path, write):
    write(tmp_path / "t.csv", "# P(f)\nf,P\n# more\n0.5,0.9\n1.5,0.3\n")
    assert read_table(tmp_path / "t.csv", "a table") == [{"f": "0.5", "P": "0.9"},
                                                         {"f": "1.5", "P": "0.3"}]


def test_read_table_names_a_missing_file_and_what_was_expected(tmp_path):
    with pytest.raises(ToolError) as e:
        read_table(tmp_path / "sweep.csv", "the sweep table")
    assert str(e.value) == (f"cannot read {tmp_path / 'sweep.csv'}: No such file or directory "
                            "(expected the sweep table)")


def test_read_table_names_a_file_that_is_not_text(tmp_path):
    (tmp_path / "gr.csv").write_bytes(b"r,g\n\xff\xfe\x00\n")
    with pytest.raises(ToolError) as e:
        read_table(tmp_path / "gr.csv", "g(r)")
    assert str(e.value).startswith(f"{tmp_path / 'gr.csv'}: not a CSV table")


def test_angle_folder_of_a_row_and_of_the_stiff_point(tmp_path):
    # theta printed with two decimals, padded to five characters.
    assert angle_folder(str(tmp_path), {"theta": "0", "state": "static"}) == \
        str(tmp_path / "angle_00.00_static")
    assert angle_folder(str(tmp_path), {"theta": 19.5, "state": "stopped"}) == \
        str(tmp_path / "angle_19.50_stopped")
    assert angle_folder(str(tmp_path), {"theta": "21", "state": "flowing"}, stiff=True) == \
        str(tmp_path / "angle_21.00_stiff")


def test_bulk_ke_from_the_angles_analysis(tmp_path, write):
    write(tmp_path / "angle_21.00_flowing" / "analysis.json",
          '{"ke_trans_per_sphere_mgd_bulk": {"value": 5.8, "error": 0.1}}')
    row = {"theta": "21", "state": "flowing", "ke": "6", "ke_err": "0.2"}
    assert bulk_ke(str(tmp_path), row) == (5.8, 0.1, True)


def test_bulk_ke_of_the_stiff_point_from_its_own_folder(tmp_path, write):
    write(tmp_path / "angle_21.00_stiff" / "analysis.json",
          '{"ke_trans_per_sphere_mgd_bulk": {"value": 4.5}}')
    value, error, from_analysis = bulk_ke(str(tmp_path), {"theta": "21", "state": "flowing"},
                                          stiff=True)
    assert (value, from_analysis) == (4.5, True) and math.isnan(error)


@pytest.mark.parametrize("analysis", [None, "{not json", '{"other": 1}',
                                      '{"ke_trans_per_sphere_mgd_bulk": 3}'])
def test_bulk_ke_falls_back_to_the_tables_ke(tmp_path, write, analysis):
    if analysis is not None:
        write(tmp_path / "angle_20.00_flowing" / "analysis.json", analysis)
    row = {"theta": "20", "state": "flowing", "ke": "10", "ke_err": "1"}
    assert bulk_ke(str(tmp_path), row) == (10.0, 1.0, False)
