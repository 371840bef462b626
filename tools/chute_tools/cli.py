"""The frame the chute-tools commands share: their argument parser, exit codes and one-line
errors, and matplotlib imported only when a command draws."""
import argparse
import math
import sys

OK, ERROR, USAGE, NO_MATPLOTLIB = 0, 1, 2, 3  # USAGE is argparse's own exit code

EXIT_CODES = """exit codes:
  0  done
  1  a missing or damaged input file (one line on stderr naming it)
  2  usage (argparse's message)
  3  matplotlib missing for this interpreter (the plot commands only)"""


class ToolError(Exception):
    """A missing or damaged input: its message is the one line the command prints."""


class MatplotlibMissing(Exception):
    """This interpreter cannot import matplotlib."""


def command_parser(name, description):
    """The parser of `chute-tools NAME RUN_DIR`; its help is the command's module docstring."""
    parser = argparse.ArgumentParser(prog=f"chute-tools {name}", description=description,
                                     epilog=EXIT_CODES,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUN_DIR", help="the run folder to read")
    return parser


def run_command(name, description, body, argv):
    """Parses argv (sys.argv[1:] when None) and calls body(RUN_DIR); the exit code. A usage error
    leaves through argparse's SystemExit (USAGE); a failure the command foresaw is one line."""
    args = command_parser(name, description).parse_args(argv)
    try:
        body(args.run_dir)
    except MatplotlibMissing:
        print(f"chute-tools: matplotlib not found for {sys.executable} "
              "(Debian: apt install python3-matplotlib)", file=sys.stderr)
        return NO_MATPLOTLIB
    except ToolError as e:
        print(f"chute-tools {name}: {e}", file=sys.stderr)
        return ERROR
    return OK


def pyplot():
    """matplotlib.pyplot drawing to files only (Agg). Imported here, not at the top of a module,
    so that compare-paper and every --help work where matplotlib is not installed."""
    try:
        import matplotlib
    except ImportError as e:  # numpy missing too: Debian's python3-matplotlib brings both
        raise MatplotlibMissing() from e
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path, dpi):
    """Writes fig to path and closes it, so that a caller drawing many runs holds no figures."""
    try:
        fig.savefig(path, dpi=dpi)
    except OSError as e:
        raise ToolError(f"cannot write {path}: {e.strerror or e}") from e
    finally:
        pyplot().close(fig)


def errorbar(ax, x, y, err, **kw):
    """ax.errorbar over the points whose x and y are finite (a missing error, nan, draws no bar),
    and nothing when none is: matplotlib 3.6 fails on a series none of whose errors is finite and
    warns on stderr over one of nan values, which a sweep still collecting has."""
    kept = [(a, b, e if math.isfinite(e) else 0.0) for a, b, e in zip(x, y, err)
            if math.isfinite(a) and math.isfinite(b)]
    if kept:
        ax.errorbar(*zip(*kept), **kw)


def legend(ax, **kw):
    """A legend only where something is labelled: matplotlib warns on stderr otherwise, and a
    partial sweep's figures may have nothing to label yet."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)
