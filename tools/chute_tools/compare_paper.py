"""A finished sweep beside the paper: prints a Markdown table of the paper's numbers and claims
(Silbert et al., Granular "glass" transition) with the sweep's own, and the stepping wall time.

Reads RUN_DIR/sweep.csv, RUN_DIR/summary.json and the thermo.csv files of the run (the wall
time is that of chute-tools stepping-time: it covers every process of a resumed run and leaves
out the time between them), and RUN_DIR/STAGES, where tools/carry-run.sh records the time of the
tables it left behind; writes nothing. It needs no
matplotlib.
"""
import csv
import json
import math
import os
import re

from . import cli, stepping_time
from .rows import angle_folder, bulk_ke

NAME = "compare-paper"
SUMMARY = "prints a Markdown table of the paper's claims beside the sweep's own numbers"
# The columns the comparison reads; ke_err and the drift columns are optional.
COLUMNS = ("theta", "state", "t_wait", "ke", "phi", "phi_err", "z_c", "s_c", "n_c", "kn")


def rows_of(run):
    """sweep.csv's rows, every cell but the state a number (nan when empty)."""
    path = os.path.join(run, "sweep.csv")
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    table = csv.DictReader(lines)
    missing = [c for c in COLUMNS if c not in (table.fieldnames or [])]
    if missing:
        raise ValueError(f"{path} has no column {', '.join(missing)}")
    out = []
    for r in table:
        for k in r:
            if k != "state":
                r[k] = float(r[k]) if r[k] not in ("", "nan") else float("nan")
        out.append(r)
    return out


def read_summary(run):
    path = os.path.join(run, "summary.json")
    with open(path) as f:
        summary = json.load(f)
    if not isinstance(summary, dict):
        raise ValueError(f"{path} is not a JSON object")
    return summary


def carried_seconds(run):
    """Seconds of stepping recorded in RUN_DIR/STAGES by tools/carry-run.sh save for the thermo
    tables that stayed behind when the run moved; 0 without the file."""
    path = os.path.join(run, "STAGES")
    if not os.path.exists(path):
        return 0.0
    seconds = 0.0
    line_form = re.compile(r"stepping_seconds: ([0-9]+(?:\.[0-9]*)?) until [0-9-]+ [0-9:]+ UTC")
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            match = line_form.fullmatch(line.rstrip("\n"))
            if not match:
                raise ValueError(f"{path}:{n}: expected 'stepping_seconds: SECONDS until DATE "
                                 f"TIME UTC'")
            seconds += float(match.group(1))
    return seconds


def stepping_hours(run):
    """Hours of stepping: what the run's thermo tables hold (stepping_time) plus what STAGES
    records of the tables left behind when the run was carried; None for a folder with neither
    (a results folder keeps no thermo tables)."""
    tables = stepping_time.thermo_tables(run)
    if not tables and not os.path.exists(os.path.join(run, "STAGES")):
        return None
    seconds = carried_seconds(run) + sum(stepping_time.table_seconds(t) for t in tables)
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


def fmt(values, digits=3):
    return ", ".join(f"{v:.{digits}f}" for v in values) if values else "none"


def yes(ok):
    return "yes" if ok else "no"


def rising(values):
    return all(b >= a for a, b in zip(values, values[1:]))


def falling(values):
    return all(b <= a for a, b in zip(values, values[1:]))


class Sweep:
    """The rows of sweep.csv by state: the sweep's own (its kn) and the stiff point's."""

    def __init__(self, run, rows, summary):
        self.run, self.summary = run, summary
        self.base_kn = summary.get("kn")
        self.rows = [r for r in rows if r["kn"] == self.base_kn]
        self.flowing = sorted((r for r in self.rows if r["state"] == "flowing"),
                              key=lambda r: -r["theta"])
        self.static = [r for r in self.rows if r["state"] == "static"]
        self.rest = ([r for r in self.rows if r["state"] == "stopped"] + self.static)
        self.stiff = [r for r in rows if r["kn"] != self.base_kn]
        # A results folder keeps no thermo tables: what needs them says so instead.
        self.has_thermo = os.path.exists(os.path.join(run, "thermo.csv"))


def repose_rows(sweep):
    summary = sweep.summary
    lo, hi = summary.get("theta_r_first_stopped_deg"), summary.get("theta_r_last_flowing_deg")
    if lo is None or hi is None:
        return []
    # chute says whether the pair brackets theta_r; a summary from before it did is judged here.
    if not summary.get("theta_r_bracketed", lo < hi):
        # Branches that disagree: a pile stopped at or above an angle that kept moving.
        return [("angle of repose θ_r", "≈ 19.4°",
                 f"no single bracket: stopped at {lo:g}°, yet moving at {hi:g}°", "no")]
    # The last angle still moving may be an unsteady one: it never stopped, nor became steady.
    moving = [r["state"] for r in sweep.rows
              if r["theta"] == hi and r["state"] in ("flowing", "unsteady")]
    return [("angle of repose θ_r", "≈ 19.4°",
             f"between {lo:g}° (stopped) and {hi:g}° ({moving[0] if moving else 'no such row'})",
             yes(lo <= 19.4 <= hi))]


def static_rows(sweep):
    if not sweep.static:
        return []
    s = sweep.static[-1]
    err = s["phi_err"] if math.isfinite(s["phi_err"]) else 0.0  # nan: a single configuration
    ok = abs(s["phi"] - 0.599) <= 0.005 + err
    return [("static φ at θ = 0", "0.599 ± 0.005", f"{s['phi']:.4f} ± {s['phi_err']:.4f}",
             yes(ok))]


def zc_verdict(zcs, sweep):
    """The paper's text gives 4 as the isostatic z_c of a static pile, not a bound on flows: z_c
    rises as θ falls (Fig. 4) and jumps at θ_r, so every flow's lies below every pile's at rest.
    Without a measured pile at rest only the rise can be judged, and the verdict says so."""
    ok = all(math.isfinite(z) for z in zcs) and rising(zcs)
    rest = [r["z_c"] for r in sweep.rest if math.isfinite(r["z_c"])]
    if not rest:
        return yes(ok) + ", no pile at rest to compare"
    return yes(ok and max(zcs) < min(rest))


def flowing_rows(sweep):
    flowing = sweep.flowing
    if not flowing:
        return []
    phis = [r["phi"] for r in flowing]
    bulk = [bulk_ke(sweep.run, r) for r in flowing]  # bulk-averaged, as in the paper's Fig. 1
    kes = [k[0] for k in bulk]
    zcs = [r["z_c"] for r in flowing]
    scs = [r["s_c"] for r in flowing]
    ncs = [r["n_c"] for r in flowing]
    return [
        ("flowing φ as θ falls", "rises",
         fmt(phis, 4) + f" (θ = {fmt([r['theta'] for r in flowing], 0)})", yes(rising(phis))),
        ("flowing KE as θ falls", "falls",
         fmt(kes, 3) + (" (bulk)" if all(k[2] for k in bulk) else " (all spheres)"),
         yes(falling(kes))),
        ("flowing z_c", "rising as θ falls, below z_c at rest", fmt(zcs), zc_verdict(zcs, sweep)),
        ("flowing s_c", "< 6, rising as θ falls", fmt(scs), yes(max(scs) < 6 and rising(scs))),
        ("flowing n_c", "finite, falling as θ falls", fmt(ncs),
         yes(min(ncs) > 0 and falling(ncs))),
    ]


def rest_rows(sweep):
    rest = sweep.rest
    if not rest:
        return []
    return [
        ("z_c at rest", "well above 4", fmt([r["z_c"] for r in rest]),
         yes(min(r["z_c"] for r in rest) > 4)),
        ("s_c at rest", "> 6 (hyperstatic)", fmt([r["s_c"] for r in rest]),
         yes(min(r["s_c"] for r in rest) > 6)),
        ("n_c at rest", "almost none plastic", fmt([r["n_c"] for r in rest], 4), ""),
    ]


def stiff_touching_pairs(sweep, s, same):
    """(stiff, soft): touching pairs of the stiff point's thermo table and of the soft angle's at
    its theta, or None where a table has none. Touching pairs need no steady state, so they
    compare even a stiff point that never settled."""
    run = sweep.run
    # The stiff folder is renamed when done: the finished one first, else the one still running.
    stiff_dir = angle_folder(run, s, stiff=True)
    if not os.path.isdir(stiff_dir):
        stiff_dir += "-running"
    hard = touching_pairs(os.path.join(stiff_dir, "thermo.csv"), s["theta"])
    # The soft rows are in the angle's own folder for a branch, else in the sweep's table.
    soft_tables = [os.path.join(angle_folder(run, r), "thermo.csv") for r in same]
    soft = next((v for v in (touching_pairs(p, s["theta"])
                             for p in soft_tables + [os.path.join(run, "thermo.csv")]) if v),
                None)
    return hard, soft


def stiff_rows(sweep):
    out = []
    for s in sweep.stiff:
        same = [r for r in sweep.flowing if r["theta"] == s["theta"]]
        averaged = math.isfinite(s["z_c"]) and math.isfinite(s["s_c"])
        hard, soft = stiff_touching_pairs(sweep, s, same)
        if hard is None and soft is None and not sweep.has_thermo:
            out.append((f"touching pairs at k_n = {s['kn']:g}, {s['theta']:g}° (last 200 τ)",
                        "fewer (lower z_c)", "needs the run folder's thermo tables", ""))
        if hard is not None and soft:
            out.append((f"touching pairs at k_n = {s['kn']:g}, {s['theta']:g}° (last 200 τ)",
                        "fewer (lower z_c)", f"{hard:.0f} against {soft:.0f} "
                        f"({100 * (hard / soft - 1):+.0f}%)"
                        + ("" if averaged else f"; the stiff point {s['state']}"),
                        yes(hard < soft)))
        if not averaged:
            # No average was taken, so there is no z_c or s_c to judge: say so, not "no".
            out.append((f"k_n = {s['kn']:g} at {s['theta']:g}° (Fig. 4 *)", "lower z_c and s_c",
                        f"{s['state']} after {s['t_wait']:g} τ: no average (last block KE "
                        f"{s['ke']:.3g}, φ {s['phi']:.4f})", "not measured"))
        elif same:
            ok = s["z_c"] < same[0]["z_c"] and s["s_c"] < same[0]["s_c"]
            out.append((f"k_n = {s['kn']:g} at {s['theta']:g}° (Fig. 4 *)", "lower z_c and s_c",
                        f"z_c {s['z_c']:.3f}, s_c {s['s_c']:.3f} against "
                        f"{same[0]['z_c']:.3f}, {same[0]['s_c']:.3f}", yes(ok)))
    return out


def drift_line(sweep):
    """The change across each average by its fitted line, or None for a sweep.csv from before
    the drift columns."""
    drifts = [r for r in sweep.flowing + sweep.stiff
              if math.isfinite(r.get("ke_drift", math.nan))]
    if not drifts:
        return None

    def one(r):
        kn = f" (k_n {r['kn']:g})" if r["kn"] != sweep.base_kn else ""
        return f"{r['theta']:g}°{kn} KE {100 * r['ke_drift']:+.1f}%, φ {r['phi_drift']:+.4f}"

    return ("change across each average by its fitted line (ke_drift, phi_drift): "
            + "; ".join(one(r) for r in drifts))


def compare(run):
    try:
        sweep = Sweep(run, rows_of(run), read_summary(run))
    except (OSError, ValueError, KeyError) as e:
        raise cli.ToolError(f"{run}: not a finished sweep ({e})") from e
    try:
        hours = stepping_hours(run)
    except (OSError, ValueError, KeyError, TypeError, csv.Error) as e:
        raise cli.ToolError(f"{run}: thermo table unreadable ({e})") from e
    table = [("quantity", "paper", "chute", "agrees")]
    table += (repose_rows(sweep) + static_rows(sweep) + flowing_rows(sweep) + rest_rows(sweep)
              + stiff_rows(sweep))
    print("| " + " | ".join(table[0]) + " |")
    print("|" + "---|" * len(table[0]))
    for row in table[1:]:
        print("| " + " | ".join(row) + " |")
    drifts = drift_line(sweep)
    if drifts:
        print("\n" + drifts)
    if hours is None:
        print("\nstepping time: no thermo tables in this folder (a results folder keeps none; "
              "its PROVENANCE.md gives the run's)")
    else:
        print(f"\nstepping time summed over the run's processes (from the thermo rates, and STAGES "
              f"for the tables left behind when it was carried; branches that ran side by side "
              f"count each): {hours:.2f} h; "
              f"{sweep.summary.get('threads', '?')} threads in the last process")


def main(argv=None) -> int:
    return cli.run_command(NAME, __doc__, compare, argv)
