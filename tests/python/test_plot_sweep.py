"""plot-sweep on a hand-made sweep folder: what each figure marks (the paper's captions of
Figures 1-5), read back from the matplotlib figures it saves (ported from
tests/PlotSweepTest.cpp)."""
import math
import os

import pytest
from matplotlib.figure import Figure

from chute_tools import plot_sweep

FIGURES = ("fig1_phi_ke.png", "fig2_pf.png", "fig3_gr.png", "fig4_zc_nc_sc.png",
           "fig5_pzeta.png")
HEADER = ("theta,state,t_wait,ke,ke_err,phi,phi_err,configurations,z_c,z_c_err,n_c,n_c_err,"
          "s_c,s_c_err,kn,ke_drift,phi_drift")
# Flowing at 21, unsteady at 20, stopped at 19, the static pile at 0 (phi 0.5945, z_c 4.9,
# s_c 7.4, n_c 0.002), and a stiff point at 21 (kn 2e7).
FLOWING = "21,flowing,300,6,0.1,0.584,0.001,1000,3.75,0.01,0.35,0.001,4.97,0.01,200000,nan,nan"
UNSTEADY = "20,unsteady,2000,0.3,nan,0.589,nan,0,nan,nan,nan,nan,nan,nan,200000,nan,nan"
STOPPED = "19,stopped,63,1e-6,1e-7,0.592,1e-5,5,5.0,0,0.0,0,7.5,0,200000,nan,nan"
STATIC = "0,static,630,8e-9,4e-10,0.5945,1e-5,5,4.9,0,0.002,0,7.4,0,200000,nan,nan"
STIFF = "21,flowing,300,5,0.1,0.585,0.001,1000,3.6,0.01,0.3,0.001,4.8,0.01,20000000,nan,nan"
# The stiff point that never became steady: its last block only, no contact statistics.
STIFF_OPEN = "21,unsteady,2000,2.2,nan,0.585,nan,0,nan,nan,nan,nan,nan,nan,20000000,nan,nan"
# A static row without numbers.
STATIC_BARE = "0,static,630,nan,nan,nan,nan,5,nan,nan,nan,nan,nan,nan,200000,nan,nan"


def sweep_csv(*rows):
    return "# comment line\n" + "\n".join((HEADER,) + rows) + "\n"


@pytest.fixture
def run(tmp_path, write):
    run = tmp_path / "run"
    write(run / "sweep.csv", sweep_csv(FLOWING, UNSTEADY, STOPPED, STATIC, STIFF))
    for folder in ("angle_21.00_flowing", "angle_19.00_stopped", "angle_00.00_static"):
        write(run / folder / "pf_linear.csv",
              "# P(f)\nf_lo,f_hi,f,P,P_err\n0,1,0.5,0.9,0\n1,2,1.5,0.3,0\n2,3,2.5,0.05,0\n")
        write(run / folder / "gr.csv",
              "# g(r)\nr_lo,r_hi,r,g,g_err\n0.9,1.1,1,5,0\n1.1,1.9,1.5,0.8,0\n"
              "1.9,2.1,2,1.3,0\n2.1,3,2.5,1,0\n")
        write(run / folder / "pzeta.csv",
              "# P(zeta)\nzeta_lo,zeta_hi,zeta,P,P_err\n0,0.5,0.25,1.5,0\n0.5,1,0.75,0.5,0\n")
    write(run / "angle_21.00_flowing" / "analysis.json",
          '{"ke_trans_per_sphere_mgd_bulk": {"value": 5.8, "error": 0.1}}')
    return run


@pytest.fixture
def draw(monkeypatch):
    """draw(run): {file name: Figure} of what plot-sweep saved, recorded as it saves them (the
    files are written too)."""
    saved = {}
    save = Figure.savefig

    def recording(fig, path, *args, **kw):
        saved[os.path.basename(path)] = fig
        return save(fig, path, *args, **kw)

    monkeypatch.setattr(Figure, "savefig", recording)

    def run_and_record(run):
        saved.clear()
        assert plot_sweep.main([str(run)]) == 0
        assert sorted(saved) == sorted(FIGURES)
        for name in FIGURES:
            assert (run / name).read_bytes()[1:4] == b"PNG", name
        return dict(saved)

    return run_and_record


def finite(values):
    return [float(v) for v in values if math.isfinite(float(v))]


def data_lines(ax):
    return [line for line in ax.get_lines() if line.get_transform() == ax.transData]


def data_x(ax):
    return sorted({x for line in data_lines(ax) for x in finite(line.get_xdata())})


def across(ax):
    """The y of the lines drawn across the axes (axhline), whose x is in axes fractions."""
    return sorted(finite(line.get_ydata()[0] for line in ax.get_lines()
                         if line.get_transform() != ax.transData))


def arrows(ax):
    return [a for a in ax.texts if getattr(a, "arrowprops", None)]


def has_dashed_edge_arrow(ax, x, y):
    """Whether ax has a dashed arrow at x in axes fractions pointing at y in data units."""
    return any(math.isclose(a.xy[0], x, abs_tol=1e-9) and math.isclose(a.xy[1], y, abs_tol=1e-9)
               and a.arrowprops.get("linestyle") == "--"
               and a.xycoords == ("axes fraction", "data") for a in arrows(ax))


def legend_entries(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend()
            for t in ax.get_legend().get_texts()]


def mentions(fig, text):
    return any(text in entry for entry in legend_entries(fig))


def stars(ax):
    """(x, face colour) of each star line."""
    return [(finite(line.get_xdata()), str(line.get_markerfacecolor()))
            for line in data_lines(ax) if line.get_marker() == "*"]


def test_fig1_spans_the_incline_with_the_static_phi_as_an_arrow(run, draw):
    phi = draw(run)["fig1_phi_ke.png"].axes[0]
    # The angles on the incline are 19-21, a degree to spare each side.
    assert phi.get_xlim() == pytest.approx((18.0, 22.0), abs=1e-9)
    assert data_x(phi)[0] >= 19.0  # no point at theta = 0
    assert has_dashed_edge_arrow(phi, 0.0, 0.5945)
    lo, hi = phi.get_ylim()
    assert lo < 0.5945 < hi, "the arrow inside the frame"


def test_fig4_marks_the_isostatic_values_and_the_static_pile(run, draw):
    zs, nc = draw(run)["fig4_zc_nc_sc.png"].axes
    assert across(zs) == [4.0, 6.0]  # isostatic z_c and s_c
    # The static z_c and s_c at the left edge, its n_c at the right on n_c's own axis.
    assert has_dashed_edge_arrow(zs, 0.0, 4.9)
    assert has_dashed_edge_arrow(zs, 0.0, 7.4)
    assert has_dashed_edge_arrow(nc, 1.0, 0.002)
    assert data_x(zs)[0] >= 19.0
    assert zs.get_xlim()[0] == pytest.approx(18.0, abs=1e-9)


def test_insets_legends_and_the_averaged_stiff_star(run, draw):
    figs = draw(run)
    # Fig. 2's inset: small forces; Fig. 3's: the second peak of g(r); Fig. 5 has none.
    assert [tuple(c.get_xlim()) for c in figs["fig2_pf.png"].axes[0].child_axes] == [(0.0, 1.5)]
    assert [tuple(c.get_xlim()) for c in figs["fig3_gr.png"].axes[0].child_axes] == [(1.5, 2.2)]
    assert figs["fig5_pzeta.png"].axes[0].child_axes == []
    # "taken to 0", not "isostatic", names the static pile.
    assert mentions(figs["fig1_phi_ke.png"], "taken to 0")
    assert mentions(figs["fig4_zc_nc_sc.png"], "taken to 0")
    assert mentions(figs["fig4_zc_nc_sc.png"], "2e+07"), "the averaged stiff point's star"
    assert stars(figs["fig1_phi_ke.png"].axes[0]) == [([21.0], "gold")]


def test_an_unsteady_stiff_point_is_an_open_star_in_fig1_and_absent_from_fig4(run, draw, write):
    write(run / "sweep.csv", sweep_csv(FLOWING, UNSTEADY, STOPPED, STATIC, STIFF_OPEN))
    figs = draw(run)
    assert mentions(figs["fig1_phi_ke.png"], "2e+07 mg/d, unsteady (last block)"), \
        legend_entries(figs["fig1_phi_ke.png"])
    assert not mentions(figs["fig4_zc_nc_sc.png"], "2e+07")
    for ax in figs["fig4_zc_nc_sc.png"].axes:
        assert stars(ax) == []
    for ax in figs["fig1_phi_ke.png"].axes:  # phi and KE both
        assert stars(ax) == [([21.0], "none")]


def test_a_static_row_without_numbers_has_no_arrow_nor_legend_entry(run, draw, write):
    write(run / "sweep.csv", sweep_csv(FLOWING, UNSTEADY, STOPPED, STATIC_BARE, STIFF))
    figs = draw(run)
    for name in ("fig1_phi_ke.png", "fig4_zc_nc_sc.png"):
        assert not mentions(figs[name], "taken to 0"), name
        for ax in figs[name].axes:
            assert arrows(ax) == [], name


def test_a_missing_sweep_table_is_one_line_and_exit_1(command, tmp_path):
    result = command(plot_sweep, tmp_path)
    assert (result.code, result.out) == (1, "")
    assert str(tmp_path / "sweep.csv") in result.err
    assert result.err.count("\n") == 1, result.err
    assert not list(tmp_path.glob("*.png"))


def test_a_partial_sweep_without_errors_or_analysis_plots_silently(entry, tmp_path, write):
    # A branch sweep collected before its branches are done: flowing rows of one configuration
    # each (no error bars anywhere) and no analysis files yet. chute draws it and shows the
    # tool's stderr, so a traceback or a matplotlib warning here would reach the user.
    run = tmp_path / "partial"
    one = "26,flowing,50,300,nan,0.53,nan,1,1.4,nan,0.5,nan,1.7,nan,200000,nan,nan"
    write(run / "sweep.csv", sweep_csv(one))
    result = entry("plot-sweep", run)
    assert (result.code, result.err) == (0, "")
    for name in FIGURES:
        assert (run / name).exists(), name
