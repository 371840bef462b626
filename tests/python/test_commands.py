"""The tools/chute-tools contract the C++ code relies on: its subcommands, --help, the exit
codes (0 ok, 1 error, 2 usage, 3 matplotlib missing) and one-line errors; plot-run and
plot-analysis on hand-made run folders."""
import ast
import os
import subprocess
import sys

import pytest
from matplotlib.figure import Figure

from chute_tools import compare_paper, plot_analysis, plot_run, plot_sweep, stepping_time

COMMANDS = {"plot-run": plot_run, "plot-sweep": plot_sweep, "plot-analysis": plot_analysis,
            "compare-paper": compare_paper, "stepping-time": stepping_time}
PLOTS = ("plot-run", "plot-sweep", "plot-analysis")
THERMO = ("step,t,theta,ke_trans,ke_rot,phi_bulk,vx_mean,surface,contacts,rebuilds,steps_per_s\n"
          "0,0,21,1.5,0,0.58,0.1,20,9000,0,0\n100,0.1,21,1.4,0.01,0.581,0.2,20,9100,1,1000\n"
          "200,0.2,21,1.3,0.02,0.582,0.3,20,9200,1,1000\n")


def one_line(text):
    return text.count("\n") == 1 and text.endswith("\n")


def test_the_entry_script_is_a_program_that_edits_no_sys_path(entry):
    source = entry.script.read_text(encoding="utf-8")
    assert source.startswith("#!/usr/bin/env python3\n")
    assert not [node for node in ast.walk(ast.parse(source))
                if isinstance(node, ast.Attribute) and node.attr == "path"
                and isinstance(node.value, ast.Name) and node.value.id == "sys"]
    # Run through its own #! line: the python3 on PATH finds chute_tools beside the script.
    p = subprocess.run([str(entry.script), "--help"], capture_output=True, encoding="utf-8",
                       timeout=60)
    assert (p.returncode, p.stderr) == (0, ""), p.stderr
    assert p.stdout.startswith("usage: chute-tools")


def test_help_lists_the_commands_and_the_exit_codes(entry):
    result = entry("--help")
    assert (result.code, result.err) == (0, "")
    for name in COMMANDS:
        assert f"tools/chute-tools {name} RUN_DIR" in result.out
    for code in ("0  done", "1  error", "2  usage", "3  matplotlib missing"):
        assert code in result.out


@pytest.mark.parametrize("name, reads", [("plot-run", "thermo.csv"), ("plot-sweep", "sweep.csv"),
                                         ("plot-analysis", "pf_linear.csv"),
                                         ("compare-paper", "summary.json"),
                                         ("stepping-time", "thermo.csv")])
def test_each_command_has_help_on_what_it_reads(entry, name, reads):
    result = entry(name, "--help")
    assert (result.code, result.err) == (0, "")
    assert result.out.startswith(f"usage: chute-tools {name} [-h] RUN_DIR")
    assert reads in result.out


@pytest.mark.parametrize("name", COMMANDS)
def test_main_help_exits_0(name, capsys):
    with pytest.raises(SystemExit) as e:
        COMMANDS[name].main(["--help"])
    assert e.value.code == 0
    assert f"chute-tools {name}" in capsys.readouterr().out


@pytest.mark.parametrize("args", [(), ("plot-everything", "run"), ("compare-paper",),
                                  ("plot-sweep", "a", "b"), ("plot-run", "--colour", "x")])
def test_usage_errors_exit_2(entry, args):
    result = entry(*args)
    assert result.code == 2
    assert result.out == "" and "usage: chute-tools" in result.err


@pytest.mark.parametrize("name", PLOTS)
def test_without_matplotlib_a_plot_command_says_so_in_one_line_and_exits_3(
        entry, without_matplotlib, tmp_path, write, name):
    # Inputs there are, so that matplotlib is all that is missing.
    write(tmp_path / "thermo.csv", THERMO)
    write(tmp_path / "sweep.csv", "theta,state\n")
    result = entry(name, tmp_path, env=without_matplotlib)
    assert (result.code, result.out) == (3, "")
    assert result.err == (f"chute-tools: matplotlib not found for {sys.executable} "
                          "(Debian: apt install python3-matplotlib)\n")
    assert not list(tmp_path.glob("*.png"))


def test_compare_paper_needs_no_matplotlib(entry, without_matplotlib, tmp_path, write):
    write(tmp_path / "sweep.csv", "theta,state,t_wait,ke,phi,phi_err,z_c,s_c,n_c,kn\n")
    write(tmp_path / "summary.json", '{"kn": 200000.0, "threads": 2}')
    write(tmp_path / "thermo.csv", "step,steps_per_s\n0,0\n3600,1\n")  # 3600 s at 1 step/s
    result = entry("compare-paper", tmp_path, env=without_matplotlib)
    assert (result.code, result.err) == (0, "")
    assert result.out.startswith("| quantity | paper | chute | agrees |\n")
    assert ": 1.00 h; 2 threads in the last process\n" in result.out


def test_the_entry_script_dispatches_to_the_command(entry, tmp_path, write):
    write(tmp_path / "thermo.csv", THERMO)
    assert entry("plot-run", tmp_path) == (0, "", "")
    assert (tmp_path / "thermo.png").read_bytes()[1:4] == b"PNG"


@pytest.fixture
def saved(monkeypatch):
    """{file name: Figure} of the figures saved, recorded as they are written."""
    figures = {}
    save = Figure.savefig

    def recording(fig, path, *args, **kw):
        figures[os.path.basename(path)] = fig
        return save(fig, path, *args, **kw)

    monkeypatch.setattr(Figure, "savefig", recording)
    return figures


def test_plot_run_draws_the_thermo_columns_against_time(command, tmp_path, write, saved):
    write(tmp_path / "thermo.csv", THERMO)
    assert command(plot_run, tmp_path) == (0, "", "")
    assert (tmp_path / "thermo.png").read_bytes()[1:4] == b"PNG"
    ke, phi, vx, contacts = saved["thermo.png"].axes
    assert list(phi.get_lines()[0].get_xdata()) == [0.0, 0.1, 0.2]
    assert list(phi.get_lines()[0].get_ydata()) == [0.58, 0.581, 0.582]
    assert list(contacts.get_lines()[0].get_ydata()) == [9000.0, 9100.0, 9200.0]
    # The first rotational KE, 0, is drawn at 1e-12 on the log axis.
    assert list(ke.get_lines()[1].get_ydata()) == [1e-12, 0.01, 0.02]
    assert saved["thermo.png"].texts[0].get_text() == f"chute run {tmp_path}"


@pytest.mark.parametrize("thermo, says", [
    (None, "thermo.csv: No such file or directory"),
    ("step,t\n", "thermo.csv has no rows"),
    ("step,t,ke_trans\n0,0,1\n", "thermo.csv has no column ke_rot, phi_bulk, vx_mean, contacts"),
    # A line half written by a run still going: no phi_bulk on line 5 (line 1 is the header).
    (THERMO + "300,0.3,21,1.2,0.0", "thermo.csv: line 5: phi_bulk is None, not a number"),
])
def test_plot_run_on_a_missing_or_damaged_table_is_one_line_and_exit_1(
        command, tmp_path, write, thermo, says):
    if thermo is not None:
        write(tmp_path / "thermo.csv", thermo)
    result = command(plot_run, tmp_path)
    assert (result.code, result.out) == (1, "")
    assert says in result.err and one_line(result.err), result.err
    assert not (tmp_path / "thermo.png").exists()


@pytest.fixture
def analysed(tmp_path, write):
    """A run folder with every table of `chute analyze`, a few bins each: the pile fills the
    height bins at 0.5, 1.5 and 2.5 (3.5 is empty), and S(q)'s bin at q = 1 has no modes."""
    tables = {
        "pf_linear.csv": "f_lo,f_hi,f,P,P_err\n0,1,0.5,0.9,0.01\n1,2,1.5,0.3,0.01\n2,3,2.5,0,0\n",
        "pf_log.csv": "f_lo,f_hi,f,P,P_err\n0.1,1,0.5,0.9,0\n1,10,5,0.01,0\n",
        "gr.csv": "r_lo,r_hi,r,g,g_err\n0.9,1.1,1,5,0.1\n1.6,1.8,1.7,1.2,0.1\n1.9,2.1,2,1.3,0.1\n",
        "pzeta.csv": "zeta_lo,zeta_hi,zeta,P,P_err\n0,0.5,0.25,1.5,0\n0.5,1,0.75,0.5,0\n",
        "sq.csv": "q_lo,q_hi,q,S,S_err,modes\n0.5,1.5,1,nan,nan,0\n1.5,2.5,2,0.3,0.01,4\n"
                  "2.5,3.5,3,0.8,0.02,9\n",
        "profile_phi.csv": "h,phi,phi_err,density,density_err\n0.5,0.6,0.01,1.1,0\n"
                           "1.5,0.59,0.01,1.0,0\n2.5,0.5,0.01,0.8,0\n3.5,0,0,0,0\n",
        "profile_velocity.csv": "h,ux,ux_err,u_bagnold\n0.5,1,0.1,1.1\n1.5,2,0.1,2.1\n"
                                "2.5,3,0.1,3.1\n3.5,nan,nan,nan\n",
        "profile_temperature.csv": "h,T,T_err\n0.5,0.1,0.01\n1.5,0.2,0.01\n2.5,0.3,0.01\n3.5,0,0\n",
        "profile_stress.csv": "h,c_zz,k_zz,szz_weight,mu_eff,mu_eff_err\n"
                              "0.5,2,0.5,2.4,0.4,0.01\n1.5,1,0.3,1.4,0.4,0.01\n"
                              "2.5,0.3,0.1,0.5,0.4,0.01\n3.5,0,0,0,nan,nan\n",
        "profile_fabric.csv": "h,R_xx,R_yy,R_zz,R_xz\n0.5,0.3,0.3,0.4,0.01\n1.5,0.3,0.3,0.4,0.02\n"
                              "2.5,0.3,0.3,0.4,0.03\n3.5,0,0,0,0\n",
    }
    for name, text in tables.items():
        write(tmp_path / name, "# definitions\n" + text)
    write(tmp_path / "analysis.json", '{"n_c": {"value": 0.35}, "tan_theta": 0.38}')
    return tmp_path


def test_plot_analysis_draws_each_table(command, analysed, saved):
    names = [f"analysis_{n}.png" for n in ("pf", "gr", "pzeta", "profiles", "sq")]
    result = command(plot_analysis, analysed)
    assert (result.code, result.err) == (0, "")
    assert result.out == f"plots: {analysed}/analysis_{{pf,gr,pzeta,profiles,sq}}.png\n"
    assert sorted(saved) == sorted(names)
    for name in names:
        assert (analysed / name).read_bytes()[1:4] == b"PNG", name
    assert saved["analysis_pzeta.png"].axes[0].get_title() == \
        "frictional saturation, bulk contacts (n_c = 0.350)"
    # Heights up to a sphere above the last filled bin: 2.5 + 1.
    for ax in saved["analysis_profiles.png"].axes:
        assert ax.get_ylim() == pytest.approx((-1.0, 3.5))
    # mu_eff beside tan(theta) = 0.38.
    mu = saved["analysis_profiles.png"].axes[4]
    assert [list(line.get_xdata()) for line in mu.get_lines()][1] == [0.38, 0.38]
    # S(q) without its q = 1 bin, which has no modes.
    assert list(saved["analysis_sq.png"].axes[0].get_lines()[0].get_xdata()) == [2.0, 3.0]


@pytest.mark.parametrize("table, text, says", [
    ("pf_linear.csv", None, "pf_linear.csv: No such file or directory"),
    ("gr.csv", "# only definitions\n", "gr.csv has no rows"),
    ("profile_stress.csv", "h,c_zz\n0.5,1\n", "profile_stress.csv has no column k_zz, szz_weight, "
                                              "mu_eff"),
])
def test_plot_analysis_on_a_missing_or_damaged_table_is_one_line_and_exit_1(
        command, analysed, write, table, text, says):
    if text is None:
        (analysed / table).unlink()
    else:
        write(analysed / table, text)
    result = command(plot_analysis, analysed)
    assert (result.code, result.out) == (1, "")
    assert says in result.err and one_line(result.err), result.err
    assert str(analysed / table) in result.err


def test_stepping_time_sums_every_table_under_the_folder(entry, without_matplotlib, tmp_path,
                                                         write):
    write(tmp_path / "thermo.csv", "step,steps_per_s\n0,0\n3600,1\n")  # 3600 s at 1 step/s
    # 1000 steps at 500 per s, then a row half written by a process still running: 2 s.
    write(tmp_path / "angle_20.0_stiff" / "thermo.csv", "step,t,steps_per_s\n0,0,0\n1000,1,500\n20")
    # A branch's table one folder deeper, 0.5 s, and an empty one just started.
    write(tmp_path / "angle_22.0_up" / "branch" / "thermo.csv", "step,steps_per_s\n5,0\n10,10\n")
    write(tmp_path / "angle_23.0_up" / "thermo.csv", "")
    assert entry("stepping-time", tmp_path, env=without_matplotlib) == (0, "3602.5\n", "")


def test_stepping_time_of_a_damaged_table_names_it_and_exits_1(command, tmp_path, write):
    write(tmp_path / "thermo.csv", "step,steps_per_s\n0,0\n3600,1\n")
    write(tmp_path / "angle_21.0" / "thermo.csv", "step,t\n0,0\n")
    result = command(stepping_time, tmp_path)
    assert result.code == 1 and one_line(result.err) and result.out == ""
    assert "angle_21.0/thermo.csv has no step or steps_per_s column" in result.err
    assert command(stepping_time, tmp_path / "none").err.endswith("none: not a folder\n")
