"""Draws RUN_DIR/thermo.png from a chute run's thermo.csv: kinetic energy, bulk packing
fraction, mean flow velocity and contacts against time."""
import os

from . import cli
from .rows import read_table

NAME = "plot-run"
SUMMARY = "RUN_DIR/thermo.png: KE, phi, <v_x> and contacts against time, from thermo.csv"
COLUMNS = ("t", "ke_trans", "ke_rot", "phi_bulk", "vx_mean", "contacts")
EXPECTED = "the thermo table of a chute run"


def thermo_columns(run):
    """The columns of RUN/thermo.csv that the figure draws, as lists of numbers."""
    path = os.path.join(run, "thermo.csv")
    table = read_table(path, EXPECTED)
    if not table:
        raise cli.ToolError(f"{path} has no rows (expected {EXPECTED})")
    missing = [c for c in COLUMNS if c not in table[0]]
    if missing:
        raise cli.ToolError(f"{path} has no column {', '.join(missing)} (expected {EXPECTED})")
    col = {c: [] for c in COLUMNS}
    for line, r in enumerate(table, start=2):  # line 1 is the header
        for c in COLUMNS:
            try:
                col[c].append(float(r[c]))
            except (TypeError, ValueError):
                raise cli.ToolError(f"{path}: line {line}: {c} is {r[c]!r}, not a number "
                                    f"(expected {EXPECTED})") from None
    return col


def draw(run):
    plt = cli.pyplot()
    col = thermo_columns(run)
    t = col["t"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax[0, 0].semilogy(t, col["ke_trans"], label="translational")
    # A rotational KE of 0 has no logarithm: drawn at 1e-12 rather than left out.
    ax[0, 0].semilogy(t, [max(v, 1e-12) for v in col["ke_rot"]], label="rotational")
    ax[0, 0].set_ylabel("KE per sphere / mgd")
    cli.legend(ax[0, 0])
    ax[0, 1].plot(t, col["phi_bulk"])
    ax[0, 1].set_ylabel(r"bulk packing fraction $\phi$")
    ax[1, 0].plot(t, col["vx_mean"])
    ax[1, 0].set_ylabel(r"$\langle v_x\rangle / \sqrt{gd}$")
    ax[1, 1].plot(t, col["contacts"])
    ax[1, 1].set_ylabel("contacts")
    for a in ax[1]:
        a.set_xlabel(r"$t / \tau$")
    fig.suptitle(f"chute run {run}")
    fig.tight_layout()
    cli.save(fig, f"{run}/thermo.png", dpi=110)


def main(argv=None) -> int:
    return cli.run_command(NAME, __doc__, draw, argv)
