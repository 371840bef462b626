"""compare-paper on hand-made sweep folders whose verdicts and stepping time are worked out by
hand in the comments (ported from tests/ComparePaperTest.cpp)."""
import json

import pytest

from chute_tools import compare_paper

HEADER = ("theta,state,t_wait,ke,ke_err,phi,phi_err,configurations,z_c,z_c_err,n_c,n_c_err,"
          "s_c,s_c_err,kn")
DRIFT_HEADER = HEADER + ",ke_drift,phi_drift"

# Flowing at 21 and 20 degrees with the paper's trends, stopped at 19, static at 0 with phi
# 0.595 +- 0.001 (within 0.005 + 0.001 of 0.599), and a stiff point at 20 whose s_c (5.0) is not
# lower than the soft one's (4.9).
BASE_ROWS = [
    "21,flowing,300,20,1,0.57,0.001,1000,3.0,0.1,0.3,0.01,4.05,0.1,200000",
    "20,flowing,300,10,1,0.58,0.001,1000,3.5,0.1,0.2,0.01,4.9,0.1,200000",
    "19,stopped,100,1e-9,0,0.59,0.0001,5,4.6,0,0.01,0,6.9,0,200000",
    "0,static,50,1e-9,0,0.595,0.001,5,4.7,0,0.005,0,7.0,0,200000",
    "20,flowing,300,12,1,0.575,0.001,1000,3.2,0.1,0.1,0.01,5.0,0.1,20000000",
]
# With the drift columns: 20 degrees unsteady (the last angle still moving) and a static pile of
# one configuration (no phi error).
DRIFT_ROWS = [
    "21,flowing,300,20,1,0.57,0.001,1000,3.0,0.1,0.3,0.01,4.05,0.1,200000,-0.034,0.0012",
    "20,unsteady,2000,10,0,0.58,0,0,nan,nan,nan,nan,nan,nan,200000,nan,nan",
    "19,stopped,100,1e-9,0,0.59,0.0001,5,4.6,0,0.01,0,6.9,0,200000,nan,nan",
    "0,static,50,1e-9,nan,0.595,nan,1,4.7,0,0.005,0,7.0,0,200000,nan,nan",
    "20,flowing,300,12,1,0.575,0.001,1000,3.2,0.1,0.1,0.01,5.0,0.1,20000000,0.021,-0.0004",
]
STIFF_UNSTEADY = "20,unsteady,2000,12,0,0.575,0,0,nan,nan,nan,nan,nan,nan,20000000,0.021,-0.0004"
STIFF_STOPPED = "21,stopped,2000,1e-9,0,0.575,0,5,5.1,0,0.0,0,7.6,0,20000000,0.021,-0.0004"

SUMMARY = {"kn": 200000.0, "theta_r_first_stopped_deg": 19.0, "theta_r_last_flowing_deg": 20.0,
           "threads": 2}

# Stepping time: in the sweep's table two rows of 1000 steps at 1000 steps/s (1 s each), then
# 3598000 steps at 1000 steps/s (3598 s): 1 h; in the stiff folder 1800000 steps at 1000 steps/s,
# 0.5 h. The first row of each table has no interval before it.
BASE_THERMO = "step,steps_per_s\n0,0\n1000,1000\n2000,1000\n3600000,1000\n"
BASE_STIFF_THERMO = "step,steps_per_s\n10,0\n1800010,1000\n"

# Touching pairs: the soft angle's last 200 tau at 20 degrees are t = 150 and 300 (800 each: mean
# 800); the 21-degree rows and t = 50 (before 300 - 200) are out.
PAIRS_THERMO = ("step,t,theta,contacts,steps_per_s\n"
                "0,0,21,9000,0\n1,50,20,2000,1000\n2,150,20,800,1000\n"
                "3,300,20,800,1000\n4,310,21,5000,1000\n")
# The stiff point's last 200 tau: t = 400, 500, 600, 600 pairs each (t = 300 with 1000 is out).
PAIRS_STIFF_THERMO = ("step,t,theta,contacts,steps_per_s\n10,300,20,1000,0\n20,400,20,600,1000\n"
                      "30,500,20,600,1000\n40,600,20,600,1000\n")


def sweep_csv(header, rows, comment=True):
    return ("# comment line\n" if comment else "") + "\n".join([header] + rows) + "\n"


@pytest.fixture
def run(tmp_path, write):
    """The base sweep folder (BASE_ROWS)."""
    run = tmp_path / "run"
    write(run / "sweep.csv", sweep_csv(HEADER, BASE_ROWS))
    write(run / "summary.json", json.dumps(SUMMARY))
    write(run / "thermo.csv", BASE_THERMO)
    write(run / "angle_20.00_stiff" / "thermo.csv", BASE_STIFF_THERMO)
    # The paper's Fig. 1 KE is bulk-averaged: each flowing angle's analysis has it.
    write(run / "angle_21.00_flowing" / "analysis.json",
          '{"ke_trans_per_sphere_mgd_bulk": {"value": 19.5, "error": 0.5}}')
    write(run / "angle_20.00_flowing" / "analysis.json",
          '{"ke_trans_per_sphere_mgd_bulk": {"value": 9.5, "error": 0.5}}')
    return run


@pytest.fixture
def pairs_run(run, write):
    """The drift sweep with an unsteady stiff point at 20 degrees and thermo tables that have
    touching pairs (PAIRS_THERMO, PAIRS_STIFF_THERMO)."""
    write(run / "sweep.csv", sweep_csv(DRIFT_HEADER, DRIFT_ROWS[:4] + [STIFF_UNSTEADY], False))
    write(run / "thermo.csv", PAIRS_THERMO)
    write(run / "angle_20.00_stiff" / "thermo.csv", PAIRS_STIFF_THERMO)
    return run


def compare(command, run):
    """The printed report of a run that must succeed, with nothing on stderr."""
    result = command(compare_paper, run)
    assert (result.code, result.err) == (0, ""), result
    return result.out


def row_of(out, quantity):
    """The line of the table that starts with `quantity`; '' if there is none."""
    return next((line for line in out.splitlines() if line.startswith(f"| {quantity} |")), "")


def test_a_sweep_with_the_papers_trends_agrees_row_by_row(command, run):
    out = compare(command, run)
    assert out.startswith("| quantity | paper | chute | agrees |\n|---|---|---|---|\n")
    # 19.4 lies between 19 (stopped) and 20, a flowing row.
    assert row_of(out, "angle of repose θ_r") == (
        "| angle of repose θ_r | ≈ 19.4° | between 19° (stopped) and 20° (flowing) | yes |")
    # |0.595 - 0.599| = 0.004 <= 0.005 + 0.001.
    assert row_of(out, "static φ at θ = 0") == (
        "| static φ at θ = 0 | 0.599 ± 0.005 | 0.5950 ± 0.0010 | yes |")
    # As theta falls from 21 to 20: phi 0.57 -> 0.58 rises, bulk KE 19.5 -> 9.5 falls, z_c 3.0 ->
    # 3.5 rises and stays under the piles' at rest, 4.6 and 4.7.
    assert row_of(out, "flowing φ as θ falls") == (
        "| flowing φ as θ falls | rises | 0.5700, 0.5800 (θ = 21, 20) | yes |")
    assert "| 19.500, 9.500 (bulk) | yes |" in row_of(out, "flowing KE as θ falls")
    assert "| 3.000, 3.500 | yes" in row_of(out, "flowing z_c")
    # At rest: the stopped pile's 6.9 and the static one's 7.0, both above 6.
    assert "| 6.900, 7.000 | yes" in row_of(out, "s_c at rest")
    # The stiff point's z_c 3.2 is below 3.5, but its s_c 5.0 is above the soft 4.9.
    assert "| no |" in row_of(out, "k_n = 2e+07 at 20° (Fig. 4 *)")


def test_a_flowing_z_c_above_4_agrees_while_below_the_piles_at_rest(command, run, write):
    # 20 degrees at z_c 4.1: above the static isostatic 4, as the 20 degree run measured, yet
    # below the stopped pile's 4.6 and the static one's 4.7, and rising from 3.0: "yes".
    rows = list(BASE_ROWS)
    rows[1] = rows[1].replace(",3.5,0.1,", ",4.1,0.1,")
    write(run / "sweep.csv", sweep_csv(HEADER, rows))
    assert "| 3.000, 4.100 | yes |" in row_of(compare(command, run), "flowing z_c")
    # At 4.65 it is above the stopped pile's 4.6: no jump at theta_r, "no".
    rows[1] = rows[1].replace(",4.1,0.1,", ",4.65,0.1,")
    write(run / "sweep.csv", sweep_csv(HEADER, rows))
    assert "| 3.000, 4.650 | no |" in row_of(compare(command, run), "flowing z_c")
    # Without a pile at rest (the rows at 19 and 0 degrees dropped, and no stiff point) only the
    # rise can be judged, and the verdict says so.
    write(run / "sweep.csv", sweep_csv(HEADER, rows[:2]))
    assert "| 3.000, 4.650 | yes, no pile at rest to compare |" in row_of(
        compare(command, run), "flowing z_c")


def test_stepping_time_sums_every_thermo_table(command, run):
    # 1 h in the sweep's table and 0.5 h in the stiff folder's (BASE_THERMO).
    assert ": 1.50 h; 2 threads in the last process\n" in compare(command, run)


def test_stepping_time_adds_the_stages_a_carried_run_left_behind(command, run, write):
    # 1.5 h in the tables, and two carried stages of 1800 s and 900 s: 2.25 h.
    write(run / "STAGES", "stepping_seconds: 1800.0 until 2026-12-21 23:40 UTC\n"
                          "stepping_seconds: 900 until 2026-12-22 02:40 UTC\n")
    assert ": 2.25 h; 2 threads in the last process\n" in compare(command, run)
    # Carried stages alone, the thermo tables gone: 0.75 h.
    for table in run.glob("**/thermo.csv"):
        table.unlink()
    assert ": 0.75 h; 2 threads in the last process\n" in compare(command, run)


def test_a_damaged_stages_line_is_named(command, run, write):
    # The second line is two lines run together (one written without its newline).
    write(run / "STAGES", "stepping_seconds: 1800.0 until 2026-12-21 23:40 UTC\n"
                          "stepping_seconds: 12 until 2026-12-21 23:41 UTCstepping_seconds: 5 "
                          "until 2026-12-21 23:42 UTC\n")
    result = command(compare_paper, run)
    assert result.code != 0
    assert "STAGES:2: expected 'stepping_seconds: SECONDS until DATE TIME UTC'" in result.err


def test_no_drift_line_without_drift_columns(command, run):
    assert "change across each average" not in compare(command, run)


def test_drift_columns_an_unsteady_last_angle_and_a_single_static_configuration(
        command, run, write):
    write(run / "sweep.csv", sweep_csv(DRIFT_HEADER, DRIFT_ROWS, comment=False))
    out = compare(command, run)
    assert "and 20° (unsteady)" in row_of(out, "angle of repose θ_r")
    # One configuration: no error, judged by the paper's band alone (0.004 <= 0.005).
    assert "| yes |" in row_of(out, "static φ at θ = 0")
    # ke_drift -0.034 is -3.4 %, 0.021 is +2.1 %; the stiff row is named by its kn.
    assert ("(ke_drift, phi_drift): 21° KE -3.4%, φ +0.0012; 20° (k_n 2e+07) KE +2.1%, "
            "φ -0.0004\n") in out


def test_an_unsteady_stiff_point_is_not_measured_but_its_touching_pairs_compare(
        command, pairs_run):
    out = compare(command, pairs_run)
    assert ("unsteady after 2000 τ: no average (last block KE 12, φ 0.5750) | not measured |"
            in row_of(out, "k_n = 2e+07 at 20° (Fig. 4 *)"))
    # 600 against 800: 600 / 800 - 1 = -25 %, fewer, so yes.
    assert ("| 600 against 800 (-25%); the stiff point unsteady | yes |"
            in row_of(out, "touching pairs at k_n = 2e+07, 20° (last 200 τ)"))


def test_more_touching_pairs_is_a_no_read_from_the_finished_folder(command, pairs_run, write):
    # The finished folder's last 200 tau: 900 at t = 300 and 400; "30,4" is a line half written
    # by a run still going, passed over. The stale running folder's 100 is not read.
    write(pairs_run / "angle_20.00_stiff" / "thermo.csv",
          "step,t,theta,contacts,steps_per_s\n10,300,20,900,0\n20,400,20,900,1000\n30,4")
    write(pairs_run / "angle_20.00_stiff-running" / "thermo.csv",
          "step,t,theta,contacts,steps_per_s\n10,300,20,100,0\n")
    out = compare(command, pairs_run)
    # 900 / 800 - 1 = +12.5 %, printed to no decimals (half to even): +12.
    assert ("| 900 against 800 (+12%); the stiff point unsteady | no |"
            in row_of(out, "touching pairs at k_n = 2e+07, 20° (last 200 τ)"))


def test_while_the_stiff_point_runs_its_running_folder_is_read(command, pairs_run, write):
    (pairs_run / "angle_20.00_stiff").rename(pairs_run / "angle_20.00_stiff.done")
    write(pairs_run / "angle_20.00_stiff-running" / "thermo.csv",
          "step,t,theta,contacts,steps_per_s\n10,300,20,100,0\n")
    out = compare(command, pairs_run)
    assert "| 100 against 800" in row_of(out, "touching pairs at k_n = 2e+07, 20° (last 200 τ)")


def test_a_thermo_table_without_theta_gives_no_touching_pairs_row(command, pairs_run, write):
    # Without a theta column nothing says which rows are the soft angle's.
    write(pairs_run / "thermo.csv", "step,t,contacts,steps_per_s\n0,0,9000,0\n1,50,2000,1000\n")
    assert "touching pairs" not in compare(command, pairs_run)


def test_a_stiff_point_that_stopped_has_averages_and_is_judged(command, pairs_run, write):
    write(pairs_run / "sweep.csv", sweep_csv(DRIFT_HEADER, DRIFT_ROWS[:4] + [STIFF_STOPPED]))
    out = compare(command, pairs_run)
    # Against the soft 21-degree row: z_c 5.1 > 3.0 and s_c 7.6 > 4.05, so not lower.
    assert ("z_c 5.100, s_c 7.600 against 3.000, 4.050 | no |"
            in row_of(out, "k_n = 2e+07 at 21° (Fig. 4 *)"))


def test_a_static_phi_off_the_papers_by_more_than_the_errors_is_a_no(command, run, write):
    # |0.610 - 0.599| = 0.011 > 0.005 + 0.001.
    rows = BASE_ROWS[:3] + ["0,static,50,1e-9,0,0.610,0.001,5,4.7,0,0.005,0,7.0,0,200000"]
    write(run / "sweep.csv", sweep_csv(HEADER, rows + BASE_ROWS[4:]))
    assert "| no |" in row_of(compare(command, run), "static φ at θ = 0")


def test_branches_that_disagree_bracket_nothing(command, run, write):
    # Stopped at 20 and yet flowing at 19.
    write(run / "summary.json", json.dumps(dict(SUMMARY, theta_r_first_stopped_deg=20.0,
                                                theta_r_last_flowing_deg=19.0)))
    assert ("no single bracket: stopped at 20°, yet moving at 19° | no |"
            in row_of(compare(command, run), "angle of repose θ_r"))


def test_a_results_folder_without_thermo_tables_still_compares_and_says_what_is_missing(
        command, pairs_run):
    for table in pairs_run.glob("**/thermo.csv"):
        table.unlink()
    result = command(compare_paper, pairs_run)
    assert result.code == 0, result.err
    assert "| fewer (lower z_c) | needs the run folder's thermo tables |" in result.out
    assert "stepping time: no thermo tables in this folder" in result.out
    assert "| angle of repose θ_r |" in result.out


def test_a_damaged_thermo_table_is_one_line_and_exit_1(command, run, write):
    write(run / "thermo.csv", "t,theta\n0,24\n")
    result = command(compare_paper, run)
    assert (result.code, result.out) == (1, "")
    assert f"{run}: thermo table unreadable" in result.err
    assert "no step or steps_per_s column" in result.err
    assert result.err.count("\n") == 1, result.err


def test_a_folder_without_a_sweep_is_one_line_and_exit_1(command, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    result = command(compare_paper, empty)
    assert (result.code, result.out) == (1, "")
    assert str(empty / "sweep.csv") in result.err
    assert result.err.count("\n") == 1, result.err


def test_a_sweep_table_without_kn_is_one_line_and_exit_1(command, run, write):
    write(run / "sweep.csv", "theta,state\n21,flowing\n")
    result = command(compare_paper, run)
    assert (result.code, result.out) == (1, "")
    assert f"{run}: not a finished sweep" in result.err and "kn" in result.err
    assert result.err.count("\n") == 1, result.err
