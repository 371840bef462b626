"""Draws the analysis of a chute run folder as PNGs, from the CSVs that `chute analyze` (or a
run with analyze_every > 0) writes there (pf_linear.csv, pf_log.csv, gr.csv, pzeta.csv, sq.csv,
profile_{phi,velocity,temperature,stress,fabric}.csv; analysis.json for n_c and tan(theta)):

  analysis_pf.png        P(f): semi-log on linear bins (exponential tail, linear inset near
                         f = 0 for the small-force plateau) and log-log on logarithmic bins
  analysis_gr.png        g(r) of the bulk slab, inset near the split second peak (sqrt 3 d, 2 d)
  analysis_pzeta.png     P(zeta), zeta = F_t / (mu F_n); contacts at zeta = 1 are plastic
  analysis_profiles.png  phi, u_x with the Bagnold fit, T, sigma_zz against the weight above,
                         mu_eff against tan(theta), and the fabric, against height above the bed
  analysis_sq.png        S(q) of the bulk slab

Shaded bands are one standard error (block averages). It prints the names of the files written.
"""
import json
import math
import os

from . import cli

NAME = "plot-analysis"
SUMMARY = "RUN_DIR/analysis_*.png: P(f), g(r), P(zeta), profiles and S(q), from its CSVs"
EXPECTED = "a table of `chute analyze`"


def load(run, name, *columns):
    """A CSV of the analysis as a structured array, with at least `columns`; its '#' lines hold
    the definitions."""
    import numpy as np

    path = os.path.join(run, name)
    try:
        with open(path) as f:
            lines = [line for line in f if not line.startswith("#")]
    except OSError as e:
        raise cli.ToolError(f"cannot read {path}: {e.strerror or e} (expected {EXPECTED})") from e
    except UnicodeDecodeError as e:
        raise cli.ToolError(f"{path}: not a CSV table ({e}; expected {EXPECTED})") from e
    if len(lines) < 2:
        raise cli.ToolError(f"{path} has no rows (expected {EXPECTED})")
    try:
        # One row would read as a 0-d array, which cannot be masked as the plots do.
        table = np.atleast_1d(np.genfromtxt(lines, delimiter=",", names=True))
    except ValueError as e:
        raise cli.ToolError(f"{path}: not a CSV table ({e}; expected {EXPECTED})") from e
    missing = [c for c in columns if c not in (table.dtype.names or ())]
    if missing:
        raise cli.ToolError(f"{path} has no column {', '.join(missing)} (expected {EXPECTED})")
    return table


def band(ax, x, t, col, label=None, **kw):
    """Plots column col of table t against x with a one-error band where errors exist."""
    import numpy as np

    y = t[col]
    (line,) = ax.plot(x, y, label=label, **kw)
    err = f"{col}_err"
    if err in t.dtype.names:
        e = t[err]
        ok = np.isfinite(e) & np.isfinite(y)
        if ok.any():
            ax.fill_between(x[ok], (y - e)[ok], (y + e)[ok], color=line.get_color(), alpha=0.25,
                            lw=0)
    return line


def hband(ax, h, t, col, label=None, **kw):
    """Plots column col of table t horizontally against heights h, with a one-error band."""
    import numpy as np

    x = t[col]
    (line,) = ax.plot(x, h, label=label, **kw)
    err = f"{col}_err"
    if err in t.dtype.names:
        e = t[err]
        ok = np.isfinite(e) & np.isfinite(x)
        if ok.any():
            ax.fill_betweenx(h[ok], (x - e)[ok], (x + e)[ok], color=line.get_color(), alpha=0.25,
                             lw=0)
    return line


def positive(y):
    """y with its non-positive values nan: a gap on a log axis, not a drop to it."""
    import numpy as np

    return np.where(np.asarray(y) > 0, y, np.nan)


def plot_pf(run, out):
    lin, log = load(run, "pf_linear.csv", "f", "P"), load(run, "pf_log.csv", "f", "P")
    fig, ax = cli.pyplot().subplots(1, 2, figsize=(10, 4.2))
    ax[0].semilogy(lin["f"], positive(lin["P"]), "o-", ms=3)
    ax[0].set_xlabel("f = F_n / <F_n>(z)")
    ax[0].set_ylabel("P(f)")
    ax[0].set_title("linear bins: exponential tail")
    inset = ax[0].inset_axes([0.55, 0.55, 0.42, 0.4])
    small = lin["f"] <= 2.0
    band(inset, lin["f"][small], lin[small], "P")
    inset.set_xlim(0, 2)
    inset.set_ylim(bottom=0)
    inset.set_title("small f", fontsize=8)
    inset.tick_params(labelsize=7)
    ax[1].loglog(log["f"], positive(log["P"]), "o-", ms=3)
    ax[1].set_xlabel("f")
    ax[1].set_ylabel("P(f)")
    ax[1].set_title("logarithmic bins: small-force plateau")
    fig.tight_layout()
    cli.save(fig, os.path.join(out, "analysis_pf.png"), dpi=120)


def plot_gr(run, out):
    t = load(run, "gr.csv", "r", "g")
    fig, ax = cli.pyplot().subplots(figsize=(6.5, 4.5))
    band(ax, t["r"], t, "g")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("r / d")
    ax.set_ylabel("g(r)")
    ax.set_title("pair correlation, bulk slab")
    inset = ax.inset_axes([0.5, 0.45, 0.46, 0.5])
    near = (t["r"] >= 1.5) & (t["r"] <= 2.3)
    band(inset, t["r"][near], t[near], "g")
    for r0 in (math.sqrt(3.0), 2.0):
        inset.axvline(r0, color="0.5", ls=":", lw=0.8)
    inset.set_title("second peak: sqrt(3) d and 2 d", fontsize=8)
    inset.tick_params(labelsize=7)
    fig.tight_layout()
    cli.save(fig, os.path.join(out, "analysis_gr.png"), dpi=120)


def plot_pzeta(run, out, summary):
    t = load(run, "pzeta.csv", "zeta", "P")
    fig, ax = cli.pyplot().subplots(figsize=(6.5, 4.5))
    ax.semilogy(t["zeta"], positive(t["P"]), "o-", ms=3)
    ax.set_xlabel("zeta = F_t / (mu F_n)")
    ax.set_ylabel("P(zeta)")
    nc = summary.get("n_c", {}).get("value")
    ax.set_title("frictional saturation, bulk contacts"
                 + (f" (n_c = {nc:.3f})" if isinstance(nc, float) else ""))
    fig.tight_layout()
    cli.save(fig, os.path.join(out, "analysis_pzeta.png"), dpi=120)


def plot_profiles(run, out, summary):
    phi = load(run, "profile_phi.csv", "h", "phi", "density")
    vel = load(run, "profile_velocity.csv", "ux", "u_bagnold")
    tem = load(run, "profile_temperature.csv", "T")
    st = load(run, "profile_stress.csv", "c_zz", "k_zz", "szz_weight", "mu_eff")
    fab = load(run, "profile_fabric.csv", "R_xx", "R_yy", "R_zz", "R_xz")
    filled = phi["density"] > 0
    # Up to a sphere above the pile's top: the empty bins above it would squash the profiles.
    top = phi["h"][filled].max() + 1.0 if filled.any() else phi["h"].max()
    fig, ax = cli.pyplot().subplots(2, 3, figsize=(13, 8), sharey=True)
    h = phi["h"]
    hband(ax[0, 0], h, phi, "phi")
    ax[0, 0].set_xlabel("phi")
    hband(ax[0, 1], h, vel, "ux", label="u_x")
    ax[0, 1].plot(vel["u_bagnold"], h, "--", label="Bagnold fit")
    ax[0, 1].set_xlabel("u_x / sqrt(g d)")
    cli.legend(ax[0, 1], fontsize=8)
    hband(ax[0, 2], h, tem, "T")
    ax[0, 2].set_xlabel("T / m g d")
    szz = st["c_zz"] + st["k_zz"]
    ax[1, 0].plot(szz, h, label="sigma_zz (contact + kinetic)")
    ax[1, 0].plot(st["szz_weight"], h, "--", label="weight above")
    ax[1, 0].set_xlabel("stress / (m g / d^2)")
    cli.legend(ax[1, 0], fontsize=8)
    hband(ax[1, 1], h, st, "mu_eff", label="-sigma_zx / sigma_zz")
    tan = summary.get("tan_theta")
    if isinstance(tan, float):
        ax[1, 1].axvline(tan, color="0.4", ls=":", label="tan theta")
    ax[1, 1].set_xlim(-0.2, 1.0)
    ax[1, 1].set_xlabel("mu_eff")
    cli.legend(ax[1, 1], fontsize=8)
    for comp in ("R_xx", "R_yy", "R_zz", "R_xz"):
        ax[1, 2].plot(fab[comp], h, label=comp)
    ax[1, 2].set_xlabel("fabric <n_a n_b>")
    cli.legend(ax[1, 2], fontsize=8)
    for a in ax.flat:
        a.set_ylim(-1.0, top)
    for a in ax[:, 0]:
        a.set_ylabel("height above bed top / d")
    fig.tight_layout()
    cli.save(fig, os.path.join(out, "analysis_profiles.png"), dpi=120)


def plot_sq(run, out):
    t = load(run, "sq.csv", "q", "S", "modes")
    fig, ax = cli.pyplot().subplots(figsize=(6.5, 4.5))
    ok = t["modes"] > 0  # a q bin without modes has no S(q)
    band(ax, t["q"][ok], t[ok], "S")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("q d")
    ax.set_ylabel("S(q)")
    ax.set_title("structure factor, bulk slab")
    fig.tight_layout()
    cli.save(fig, os.path.join(out, "analysis_sq.png"), dpi=120)


def analysis_summary(run):
    """analysis.json's numbers for the titles; none when it is missing or damaged, as the
    figures draw without them."""
    try:
        with open(os.path.join(run, "analysis.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return {}
    return summary if isinstance(summary, dict) else {}


def draw(run):
    cli.pyplot()  # before any reading: without matplotlib, that is what to say
    summary = analysis_summary(run)
    plot_pf(run, run)
    plot_gr(run, run)
    plot_pzeta(run, run, summary)
    plot_profiles(run, run, summary)
    plot_sq(run, run)
    print(f"plots: {run}/analysis_{{pf,gr,pzeta,profiles,sq}}.png")


def main(argv=None) -> int:
    return cli.run_command(NAME, __doc__, draw, argv)
