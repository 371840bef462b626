#!/usr/bin/python3
"""A finished sweep beside the paper: prints a Markdown table of the paper's numbers and claims
(Silbert et al., Granular "glass" transition) with the sweep's own, and the stepping wall time.

Usage: /usr/bin/python3 tools/compare-paper.py RUN_DIR
Reads RUN_DIR/sweep.csv, RUN_DIR/summary.json and the thermo.csv files of the run (the wall
time is the sum of the thermo rows' step counts over their measured rates, so it covers every
process of a resumed run and leaves out the time between them).
"""
import csv
import glob
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_rows import angle_folder, bulk_ke  # noqa: E402


def rows_of(run):
    with open(os.path.join(run, "sweep.csv")) as f:
        lines = [l for l in f if not l.startswith("#")]
    out = []
    for r in csv.DictReader(lines):
        for k in r:
            if k != "state":
                r[k] = float(r[k]) if r[k] not in ("", "nan") else float("nan")
        out.append(r)
    return out


def stepping_hours(run):
    seconds = 0.0
    for path in [os.path.join(run, "thermo.csv")] + glob.glob(os.path.join(run, "angle_*", "thermo.csv")):
        with open(path) as f:
            previous = None
            for r in csv.DictReader(f):
                try:
                    step, rate = int(r["step"]), float(r["steps_per_s"])
                except (TypeError, ValueError):
                    continue  # a line half written by a branch still running
                if previous is not None and rate > 0 and step > previous:
                    seconds += (step - previous) / rate
                previous = step
    return seconds / 3600.0


def touching_pairs(path, theta, span=200.0):
    """Mean touching pairs (bed included) over the last `span` tau of a thermo table's rows at
    `theta`, or None if it has no such rows or no t, theta or contacts column."""
    rows = []
    try:
        with open(path) as f:
            table = csv.DictReader(f)
            if not {"t", "theta", "contacts"} <= set(table.fieldnames or []):
                return None
            for r in table:
                try:
                    t, th, c = float(r["t"]), float(r["theta"]), float(r["contacts"])
                except (TypeError, ValueError):
                    continue  # a line half written by a run still going
                if abs(th - theta) < 1e-9:
                    rows.append((t, c))
    except OSError:
        return None
    if not rows:
        return None
    last = rows[-1][0]
    window = [c for t, c in rows if t >= last - span]
    return sum(window) / len(window)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: compare-paper.py RUN_DIR")
    run = sys.argv[1]
    try:
        rows = rows_of(run)
        summary = json.load(open(os.path.join(run, "summary.json")))
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"compare-paper: {run}: not a finished sweep ({e})")
    base_kn = summary.get("kn")
    sweep = [r for r in rows if r["kn"] == base_kn]
    flowing = sorted((r for r in sweep if r["state"] == "flowing"), key=lambda r: -r["theta"])
    static = [r for r in sweep if r["state"] == "static"]
    stopped = [r for r in sweep if r["state"] == "stopped"]
    rest = stopped + static
    stiff = [r for r in rows if r["kn"] != base_kn]
    try:
        hours = stepping_hours(run)
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"compare-paper: {run}: thermo table unreadable ({e})")

    def fmt(values, digits=3):
        return ", ".join(f"{v:.{digits}f}" for v in values) if values else "none"

    lo, hi = summary.get("theta_r_first_stopped_deg"), summary.get("theta_r_last_flowing_deg")
    table = [("quantity", "paper", "chute", "agrees")]
    # chute says whether the pair brackets theta_r; a summary from before it did is judged here.
    bracketed = summary.get("theta_r_bracketed", lo is not None and hi is not None and lo < hi)
    if lo is not None and hi is not None and not bracketed:
        # Branches that disagree: a pile stopped at or above an angle that kept moving.
        table.append(("angle of repose θ_r", "≈ 19.4°",
                      f"no single bracket: stopped at {lo:g}°, yet moving at {hi:g}°", "no"))
    elif lo is not None and hi is not None:
        # The last angle still moving may be an unsteady one: it never stopped, nor became steady.
        moving = [r["state"] for r in sweep if r["theta"] == hi and r["state"] in ("flowing", "unsteady")]
        table.append(("angle of repose θ_r", "≈ 19.4°",
                      f"between {lo:g}° (stopped) and {hi:g}° ({moving[0] if moving else 'no such row'})",
                      "yes" if lo <= 19.4 <= hi else "no"))
    if static:
        s = static[-1]
        err = s["phi_err"] if math.isfinite(s["phi_err"]) else 0.0  # nan: a single configuration
        ok = abs(s["phi"] - 0.599) <= 0.005 + err
        table.append(("static φ at θ = 0", "0.599 ± 0.005", f"{s['phi']:.4f} ± {s['phi_err']:.4f}",
                      "yes" if ok else "no"))
    if flowing:
        phis = [r["phi"] for r in flowing]
        table.append(("flowing φ as θ falls", "rises", fmt(phis, 4) + f" (θ = {fmt([r['theta'] for r in flowing], 0)})",
                      "yes" if all(b >= a for a, b in zip(phis, phis[1:])) else "no"))
        bulk = [bulk_ke(run, r) for r in flowing]  # bulk-averaged, as in the paper's Fig. 1
        kes = [k[0] for k in bulk]
        table.append(("flowing KE as θ falls", "falls",
                      fmt(kes, 3) + (" (bulk)" if all(k[2] for k in bulk) else " (all spheres)"),
                      "yes" if all(b <= a for a, b in zip(kes, kes[1:])) else "no"))
        zcs = [r["z_c"] for r in flowing]
        table.append(("flowing z_c", "< 4, rising as θ falls", fmt(zcs),
                      "yes" if max(zcs) < 4 and all(b >= a for a, b in zip(zcs, zcs[1:])) else "no"))
        scs = [r["s_c"] for r in flowing]
        table.append(("flowing s_c", "< 6, rising as θ falls", fmt(scs),
                      "yes" if max(scs) < 6 and all(b >= a for a, b in zip(scs, scs[1:])) else "no"))
        ncs = [r["n_c"] for r in flowing]
        table.append(("flowing n_c", "finite, falling as θ falls", fmt(ncs),
                      "yes" if min(ncs) > 0 and all(b <= a for a, b in zip(ncs, ncs[1:])) else "no"))
    if rest:
        table.append(("z_c at rest", "well above 4", fmt([r["z_c"] for r in rest]),
                      "yes" if min(r["z_c"] for r in rest) > 4 else "no"))
        table.append(("s_c at rest", "> 6 (hyperstatic)", fmt([r["s_c"] for r in rest]),
                      "yes" if min(r["s_c"] for r in rest) > 6 else "no"))
        table.append(("n_c at rest", "almost none plastic", fmt([r["n_c"] for r in rest], 4), ""))
    for s in stiff:
        same = [r for r in flowing if r["theta"] == s["theta"]]
        averaged = math.isfinite(s["z_c"]) and math.isfinite(s["s_c"])
        # Touching pairs need no steady state, so they compare even a stiff point that never
        # settled. The stiff folder is renamed when done; the soft rows are in the angle's own
        # folder for a branch, else in the sweep's table.
        stiff_dir = angle_folder(run, s, stiff=True)
        if not os.path.isdir(stiff_dir):
            stiff_dir += "-running"
        hard = touching_pairs(os.path.join(stiff_dir, "thermo.csv"), s["theta"])
        soft_tables = [os.path.join(angle_folder(run, r), "thermo.csv") for r in same]
        soft = next((v for v in (touching_pairs(p, s["theta"])
                                 for p in soft_tables + [os.path.join(run, "thermo.csv")]) if v),
                    None)
        if hard is not None and soft:
            table.append((f"touching pairs at k_n = {s['kn']:g}, {s['theta']:g}° (last 200 τ)",
                          "fewer (lower z_c)", f"{hard:.0f} against {soft:.0f} "
                          f"({100 * (hard / soft - 1):+.0f}%)"
                          + ("" if averaged else f"; the stiff point {s['state']}"),
                          "yes" if hard < soft else "no"))
        if not averaged:
            # No average was taken, so there is no z_c or s_c to judge: say so, not "no".
            table.append((f"k_n = {s['kn']:g} at {s['theta']:g}° (Fig. 4 *)", "lower z_c and s_c",
                          f"{s['state']} after {s['t_wait']:g} τ: no average (last block KE "
                          f"{s['ke']:.3g}, φ {s['phi']:.4f})", "not measured"))
        elif same:
            ok = s["z_c"] < same[0]["z_c"] and s["s_c"] < same[0]["s_c"]
            table.append((f"k_n = {s['kn']:g} at {s['theta']:g}° (Fig. 4 *)", "lower z_c and s_c",
                          f"z_c {s['z_c']:.3f}, s_c {s['s_c']:.3f} against {same[0]['z_c']:.3f}, {same[0]['s_c']:.3f}",
                          "yes" if ok else "no"))
    print("| " + " | ".join(table[0]) + " |")
    print("|" + "---|" * len(table[0]))
    for row in table[1:]:
        print("| " + " | ".join(row) + " |")
    # sweep.csv files from before the drift columns have none.
    drifts = [r for r in flowing + stiff if math.isfinite(r.get("ke_drift", math.nan))]
    if drifts:
        print("\nchange across each average by its fitted line (ke_drift, phi_drift): " + "; ".join(
            f"{r['theta']:g}°{' (k_n ' + format(r['kn'], 'g') + ')' if r['kn'] != base_kn else ''} "
            f"KE {100 * r['ke_drift']:+.1f}%, φ {r['phi_drift']:+.4f}" for r in drifts))
    print(f"\nstepping time summed over the run's processes (from the thermo rates; branches that ran "
          f"side by side count each): {hours:.2f} h; "
          f"{summary.get('threads', '?')} threads in the last process")


if __name__ == "__main__":
    main()
