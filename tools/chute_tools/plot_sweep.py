"""Draws the paper's Figures 1-5 from a `chute sweep` folder: phi and KE against theta (fig1),
P(f) with its small-force inset (fig2), g(r) with the second-peak inset (fig3), n_c, z_c, s_c
against theta with the isostatic values (fig4) and P(zeta) (fig5), as RUN_DIR/fig*.png.
Reads RUN_DIR/sweep.csv, and each RUN_DIR/angle_*/ folder's pf_linear.csv, gr.csv, pzeta.csv
and analysis.json where they exist.
The stiff point (the sweep.csv row whose kn differs from the sweep's, paper Fig. 4 "*") is drawn
as a star in fig1 and fig4; one without an average (unsteady: its last block only) is an open
star in fig1 and absent from fig4. As in the paper, the static pile (theta taken down to 0 from the
stopped state) is not a point at theta = 0 but a dashed arrow at the edge of fig1 and fig4, so
that the axis spans the angles measured on the incline. Folders of branches still running are
left out."""
import glob
import math
import os

from . import cli
from .rows import bulk_ke, num, read_table

NAME = "plot-sweep"
SUMMARY = "RUN_DIR/fig1..fig5_*.png: the paper's Figures 1-5, from sweep.csv and angle_*/"
SWEEP = "the table of a `chute sweep` folder"
ANALYSIS = "an analysis table of `chute analyze`"
STAR = dict(marker="*", ms=14, ls="none", mfc="gold", mec="k", zorder=5)

# Figures 2, 3 and 5: (file, table, x and y columns, axis labels, log y, the inset's x window,
# its place in axes fractions, where the legend goes). The inset and the legend go where the
# curves leave room.
DISTRIBUTIONS = [
    ("fig2_pf.png", "pf_linear.csv", "f", "P", "f", "P(f)", True, (0, 1.5),
     [0.55, 0.55, 0.4, 0.4], "lower left"),
    ("fig3_gr.png", "gr.csv", "r", "g", "r / d", "g(r)", False, (1.5, 2.2),
     [0.36, 0.4, 0.36, 0.5], "upper right"),
    ("fig5_pzeta.png", "pzeta.csv", "zeta", "P", r"$\zeta$", r"P($\zeta$)", True, None, None,
     "best"),
]


def column(table, name):
    return [num(r.get(name)) for r in table]


class SweepRows:
    """sweep.csv's rows by what each figure makes of them."""

    def __init__(self, table):
        # The stiff point: a row measured with another kn than the sweep's (its first row).
        main_kn = num(table[0].get("kn")) if table else math.nan
        stiff = [r for r in table if not math.isnan(main_kn) and num(r.get("kn")) != main_kn]
        table = [r for r in table if r not in stiff]
        self.flowing = [r for r in table if r["state"] == "flowing"]
        # An unsteady row holds its last block, not an average: drawn apart, open.
        self.unsteady = [r for r in table if r["state"] == "unsteady"]
        self.stopped = [r for r in table if r["state"] == "stopped"]
        self.static = [r for r in table if r["state"] == "static"]
        self.measured = [r for r in table if r["state"] != "static"]  # on the incline, stiff aside
        self.incline = self.measured + stiff
        self.stiff_label = f"$k_n$ = {num(stiff[0]['kn']):.0e} mg/d" if stiff else ""
        # A stiff point that never became steady has its last block only: open in fig1, absent
        # from fig4 (it has no contact statistics).
        self.stiff_open = [r for r in stiff if not math.isfinite(num(r.get("z_c")))]
        self.stiff = [r for r in stiff if r not in self.stiff_open]


def sweep_rows(run):
    path = os.path.join(run, "sweep.csv")
    table = read_table(path, SWEEP)
    if table and not {"theta", "state"} <= set(table[0]):
        raise cli.ToolError(f"{path} has no theta or state column (expected {SWEEP})")
    return SweepRows(table)


def angle_folders(run):
    """(theta, state, folder) of each finished angle folder, steepest first."""
    out = []
    for d in sorted(glob.glob(os.path.join(run, "angle_*"))):
        parts = os.path.basename(d).split("_")
        if len(parts) < 3 or parts[2].endswith("running"):
            continue
        out.append((float(parts[1]), parts[2], d))
    return sorted(out, key=lambda t: -t[0])


def static_arrow(ax, value, colour, side="left"):
    """The paper's dashed arrow: the static pile's value at the edge of the axes. False when there
    is no value to draw."""
    if not math.isfinite(value):
        return False
    edge, tail = (0.0, 0.1) if side == "left" else (1.0, 0.9)
    ax.annotate("", xy=(edge, value), xycoords=("axes fraction", "data"), xytext=(tail, value),
                textcoords=("axes fraction", "data"), annotation_clip=False,
                arrowprops=dict(arrowstyle="->", linestyle="--", color=colour, lw=1.5))
    # Kept clear of the frame, where an arrow would hide in the axis line.
    lo, hi = ax.get_ylim()
    pad = 0.05 * (hi - lo)
    ax.set_ylim(min(lo, value - pad), max(hi, value + pad))
    return True


def incline_range(ax, thetas):
    """The x axis over the angles measured on the incline, with a degree to spare."""
    finite = [t for t in thetas if math.isfinite(t)]
    if finite:
        ax.set_xlim(min(finite) - 1, max(finite) + 1)


def draw_fig1(plt, run, s):
    """phi (top) and KE (bottom) against theta."""
    fig, ax = plt.subplots(2, 1, figsize=(5, 6), sharex=True)
    cli.errorbar(ax[0], column(s.flowing, "theta"), column(s.flowing, "phi"),
                 column(s.flowing, "phi_err"), fmt="o-", c="C0", label="flowing")
    if s.unsteady:
        ax[0].plot(column(s.unsteady, "theta"), column(s.unsteady, "phi"), "o", mfc="none",
                   c="C0", label="unsteady (last block)")
    if s.stopped:
        cli.errorbar(ax[0], column(s.stopped, "theta"), column(s.stopped, "phi"),
                     column(s.stopped, "phi_err"), fmt="s", c="C1", label="stopped")
    # KE as in the paper's Fig. 1: bulk-averaged, from each angle's analysis.
    kes = [bulk_ke(run, r) for r in s.flowing]
    cli.errorbar(ax[1], column(s.flowing, "theta"), [k[0] for k in kes], [k[1] for k in kes],
                 fmt="o-", c="C0")
    if s.unsteady:
        ax[1].plot(column(s.unsteady, "theta"), [bulk_ke(run, r)[0] for r in s.unsteady], "o",
                   mfc="none", c="C0")
    if s.stiff:
        ax[0].plot(column(s.stiff, "theta"), column(s.stiff, "phi"), label=s.stiff_label, **STAR)
        ax[1].plot(column(s.stiff, "theta"), [bulk_ke(run, r, stiff=True)[0] for r in s.stiff],
                   **STAR)
    if s.stiff_open:
        open_star = dict(STAR, mfc="none")
        ax[0].plot(column(s.stiff_open, "theta"), column(s.stiff_open, "phi"),
                   label=f"{s.stiff_label}, {s.stiff_open[0]['state']} (last block)", **open_star)
        ax[1].plot(column(s.stiff_open, "theta"),
                   [bulk_ke(run, r, stiff=True)[0] for r in s.stiff_open], **open_star)
    incline_range(ax[0], column(s.incline, "theta"))
    drawn = [static_arrow(ax[0], num(r["phi"]), "C2") for r in s.static]
    if any(drawn):
        ax[0].plot([], [], ls="--", c="C2", label=r"static, $\theta$ taken to 0")
    ax[0].set_ylabel(r"$\phi$")
    cli.legend(ax[0], fontsize=8)
    ax[1].set_yscale("log")
    ax[1].set_ylabel("bulk KE / mgd" if all(k[2] for k in kes) else "KE / mgd")
    ax[1].set_xlabel(r"$\theta$ (degrees)")
    fig.tight_layout()
    cli.save(fig, os.path.join(run, "fig1_phi_ke.png"), dpi=110)


def draw_distribution(plt, run, folders, name, fname, xcol, ycol, xlabel, ylabel, logy, inset,
                      box, where):
    """One curve per angle folder of its table `fname` (Figures 2, 3 and 5)."""
    fig, a = plt.subplots(figsize=(5.5, 4))
    sub = a.inset_axes(box) if inset else None
    in_window = []
    for theta, state, d in folders:
        path = os.path.join(d, fname)
        if not os.path.exists(path):
            continue
        t = read_table(path, ANALYSIS)
        if not t:
            continue
        keys = list(t[0].keys())
        if len(keys) < 2:
            raise cli.ToolError(f"{path} has fewer than two columns (expected {ANALYSIS})")
        xk = xcol if xcol in keys else keys[0]
        yk = ycol if ycol in keys else keys[1]
        x, y = column(t, xk), column(t, yk)
        if logy:
            # An empty bin has no logarithm: a gap, not a drop to the axis.
            y = [v if v > 0 else math.nan for v in y]
        a.plot(x, y, label=f"{theta:g}° {state}")
        if sub is not None:
            sub.plot(x, y)
            in_window += [v for u, v in zip(x, y)
                          if inset[0] <= u <= inset[1] and math.isfinite(v)]
    if logy:
        a.set_yscale("log")
    if sub is not None:
        sub.set_xlim(*inset)
        if in_window:
            # Scaled to the window, or g(r)'s contact peak flattens the second one.
            lo, hi = min(in_window), max(in_window)
            pad = 0.05 * (hi - lo or 1.0)
            sub.set_ylim(lo - pad, hi + pad)
    a.set_xlabel(xlabel)
    a.set_ylabel(ylabel)
    cli.legend(a, fontsize=7, loc=where)
    fig.tight_layout()
    cli.save(fig, os.path.join(run, name), dpi=110)


def draw_fig4(plt, run, s):
    """z_c and s_c (left axis) and n_c (right axis) against theta."""
    fig, a = plt.subplots(figsize=(5.5, 4.6))
    th = column(s.measured, "theta")
    cli.errorbar(a, th, column(s.measured, "z_c"), column(s.measured, "z_c_err"), fmt="D",
                 c="C0", label="$z_c$")
    cli.errorbar(a, th, column(s.measured, "s_c"), column(s.measured, "s_c_err"), fmt="o",
                 c="C1", label="$s_c$")
    # Solid for the isostatic values, dashed for the static pile, as the paper's arrows are.
    a.axhline(4, ls="-", lw=0.8, c="C0", label="isostatic $z_c$ = 4")
    a.axhline(6, ls="-", lw=0.8, c="C1", label="isostatic $s_c$ = 6")
    a.set_xlabel(r"$\theta$ (degrees)")
    b = a.twinx()
    cli.errorbar(b, th, column(s.measured, "n_c"), column(s.measured, "n_c_err"), fmt="s",
                 c="C3", label="$n_c$")
    if s.stiff:
        st = column(s.stiff, "theta")
        a.plot(st, column(s.stiff, "z_c"), label=f"* {s.stiff_label}", **STAR)
        a.plot(st, column(s.stiff, "s_c"), **STAR)
        b.plot(st, column(s.stiff, "n_c"), **STAR)
    b.set_ylabel("$n_c$")
    incline_range(a, column(s.incline, "theta"))
    # z_c and s_c of the static pile at the left edge, n_c at the right (its own axis); `|`, not
    # `or`, so that each of the three arrows is drawn.
    drawn = [static_arrow(a, num(r["z_c"]), "C0") | static_arrow(a, num(r["s_c"]), "C1")
             | static_arrow(b, num(r["n_c"]), "C3", side="right") for r in s.static]
    if any(drawn):
        # One entry for three arrows: grey, as each takes the colour of its quantity.
        a.plot([], [], ls="--", c="0.4", label=r"static, $\theta$ taken to 0 (arrows)")
    # One legend for both axes, above them: inside, some sweep's points would fall under it.
    handles = [h for ax_ in (a, b) for h in ax_.get_legend_handles_labels()[0]]
    b.legend(handles, [h.get_label() for h in handles], loc="lower center",
             bbox_to_anchor=(0.5, 1.02), ncol=3, fontsize=8)
    fig.tight_layout()
    cli.save(fig, os.path.join(run, "fig4_zc_nc_sc.png"), dpi=110)


def draw(run):
    plt = cli.pyplot()
    s = sweep_rows(run)
    draw_fig1(plt, run, s)
    folders = angle_folders(run)
    for figure in DISTRIBUTIONS:
        draw_distribution(plt, run, folders, *figure)
    draw_fig4(plt, run, s)


def main(argv=None) -> int:
    return cli.run_command(NAME, __doc__, draw, argv)
