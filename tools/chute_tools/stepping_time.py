"""Seconds of stepping in a run folder's thermo tables: RUN_DIR/thermo.csv and every thermo.csv in
the folders under it (angle folders, the stiff point, branches), each row's steps since the row
before over its measured rate, so the time of every process of a resumed run and not the time
between them. Prints the seconds with one decimal; writes nothing. tools/carry-run.sh records
this in STAGES for the tables it leaves behind, and compare-paper adds it to STAGES's.
"""
import csv
import os

from . import cli

NAME = "stepping-time"


def thermo_tables(run):
    """Every thermo.csv under run, in a fixed order."""
    found = []
    for folder, subfolders, files in os.walk(run):
        subfolders.sort()
        if "thermo.csv" in files:
            found.append(os.path.join(folder, "thermo.csv"))
    return found


def table_seconds(path):
    """The seconds of stepping of one thermo table. A row that cannot be read (a line half
    written by a process still running) is left out; a table without a step or steps_per_s
    column is damaged."""
    seconds = 0.0
    with open(path) as f:
        table = csv.DictReader(f)
        # An empty table (a branch just started) has no header yet, and no time.
        if table.fieldnames and not {"step", "steps_per_s"} <= set(table.fieldnames):
            raise ValueError(f"{path} has no step or steps_per_s column")
        previous = None
        for r in table:
            try:
                step, rate = int(r["step"]), float(r["steps_per_s"])
            except (TypeError, ValueError):
                continue
            if previous is not None and rate > 0 and step > previous:
                seconds += (step - previous) / rate
            previous = step
    return seconds


def stepping_seconds(run):
    """The seconds of stepping of all of run's thermo tables."""
    return sum(table_seconds(path) for path in thermo_tables(run))


def print_seconds(run):
    if not os.path.isdir(run):
        raise cli.ToolError(f"{run}: not a folder")
    try:
        print(f"{stepping_seconds(run):.1f}")
    except (OSError, UnicodeDecodeError, ValueError, csv.Error) as e:
        raise cli.ToolError(str(e))


def main(argv=None) -> int:
    return cli.run_command(NAME, __doc__, print_seconds, argv)
