"""Reading a chute sweep folder: its CSV tables, the angle folder of a table row, and the
bulk-averaged kinetic energy of the paper's Fig. 1 from that angle's analysis."""
import csv
import json
import math
import os

from .cli import ToolError


def num(v):
    """A table cell as a number; nan when empty or not a number."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def read_table(path, expected):
    """The rows of the CSV table at path as dicts, its '#' lines (definitions) passed over. A
    ToolError naming the file and `expected` (what it should be) when it cannot be read."""
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(line for line in f if not line.startswith("#")))
    except OSError as e:
        raise ToolError(f"cannot read {path}: {e.strerror or e} (expected {expected})") from e
    except (UnicodeDecodeError, csv.Error) as e:
        raise ToolError(f"{path}: not a CSV table ({e}; expected {expected})") from e


def angle_folder(run, row, stiff=False):
    """RUN/angle_<theta>_<state> of a sweep.csv row (angle_<theta>_stiff for the stiff point)."""
    state = "stiff" if stiff else row["state"]
    return os.path.join(run, f"angle_{num(row['theta']):05.2f}_{state}")


def bulk_ke(run, row, stiff=False):
    """(value, error, from_analysis): the translational KE per sphere in the bulk region, averaged
    over the angle's configurations (analysis.json), as the paper's Fig. 1 plots it; the table's
    KE over every mobile sphere when the angle has no analysis."""
    try:
        with open(os.path.join(angle_folder(run, row, stiff), "analysis.json")) as f:
            ke = json.load(f)["ke_trans_per_sphere_mgd_bulk"]
        return float(ke["value"]), num(ke.get("error")), True
    except (OSError, ValueError, KeyError, TypeError):
        return num(row.get("ke")), num(row.get("ke_err")), False
