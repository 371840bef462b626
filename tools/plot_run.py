#!/usr/bin/python3
"""Draws RUN_DIR/thermo.png from a chute run's thermo.csv: kinetic energy, bulk packing
fraction, mean flow velocity and contacts against time."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_run.py RUN_DIR")
    run = sys.argv[1]
    try:
        with open(f"{run}/thermo.csv", newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"plot_run.py: cannot read {run}/thermo.csv: {e.strerror}")
    if not rows:
        sys.exit(f"plot_run.py: {run}/thermo.csv has no rows")
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    t = col["t"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax[0, 0].semilogy(t, col["ke_trans"], label="translational")
    ax[0, 0].semilogy(t, [max(v, 1e-12) for v in col["ke_rot"]], label="rotational")
    ax[0, 0].set_ylabel("KE per sphere / mgd")
    ax[0, 0].legend()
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
    fig.savefig(f"{run}/thermo.png", dpi=110)


if __name__ == "__main__":
    main()
