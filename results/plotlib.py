"""Shared helpers for the report and sweep figures.

Input is read and checked completely before anything is drawn. Any problem with an input
file raises InputError, which `run_main` turns into a one-line message on stderr and exit
code 2. Every output is written to `<name>.tmp` in the same directory and then renamed over
`<name>`, so a reader never sees a half-written file. PNGs carry no software or date
metadata, so the same inputs give byte-identical files.
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 150

# The paper's Table 1 (Bruceton research mine, trained and tested on the same data).
STAGES = ["original", "degree", "radius", "mse2d", "classifier"]
# With matcher.retrieval.k > 0 the funnel has one stage more, which the paper did not have.
STAGES_RETRIEVAL = ["original", "degree", "radius", "retrieval", "mse2d", "classifier"]
STAGE_LABELS = {
    "original": "Original data set",
    "degree": "Degree matching",
    "radius": "Radii difference",
    "retrieval": "Retrieval (k nearest)",
    "mse2d": "2D MSE",
    "classifier": "Logistic regression",
}
PROTOCOLS = ["held_out", "in_sample"]
PROTOCOL_LABELS = {"paper": "paper (Bruceton)", "held_out": "held out", "in_sample": "in sample"}
PROTOCOL_COLOURS = {"paper": "#7f7f7f", "held_out": "#1f77b4", "in_sample": "#2ca02c"}

# Colours for node degrees, used wherever a degree is shown.
DEGREE_COLOURS = {2: "#7f7f7f", 3: "#e7298a", 4: "#1b9e77", 5: "#7570b3", 6: "#e6ab02"}
DEGREE_MARKERS = {2: "o", 3: "^", 4: "s", 5: "p", 6: "h"}
MATCH_COLOUR = "#1f77b4"
NONMATCH_COLOUR = "#d62728"


def degree_colour(d):
    return DEGREE_COLOURS.get(d, "#000000")


def degree_marker(d):
    return DEGREE_MARKERS.get(d, "o")


class InputError(Exception):
    """A missing or malformed input file: `path` and what is wrong with it."""

    def __init__(self, path, what):
        super().__init__(f"{path}: {what}")
        self.path = path
        self.what = what


def setup_style():
    plt.rcParams.update({
        "figure.dpi": DPI,
        "savefig.dpi": DPI,
        "font.size": 9,
        "axes.titlesize": 10,
        "axes.labelsize": 9,
        "legend.fontsize": 8,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "grid.linewidth": 0.5,
        "svg.hashsalt": "mineloop",
        "path.simplify": True,
    })


def run_main(prog, main):
    """Run main(argv); InputError becomes a one-line message and exit code 2."""
    try:
        code = main(sys.argv[1:])
    except InputError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        sys.exit(2)
    sys.exit(code or 0)


# ---------------------------------------------------------------------------------------
# Atomic output

def _replace_from_tmp(path, write):
    tmp = path + ".tmp"
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def write_text(path, text):
    def write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    _replace_from_tmp(path, write)


def save_png(fig, path):
    def write(tmp):
        fig.savefig(tmp, format="png", dpi=DPI, metadata={"Software": None})
    _replace_from_tmp(path, write)
    plt.close(fig)


# ---------------------------------------------------------------------------------------
# Input

def require_dir(path):
    if not os.path.isdir(path):
        raise InputError(path, "no such directory")


def read_json(path):
    if not os.path.isfile(path):
        raise InputError(path, "missing")
    try:
        with open(path, "r", encoding="utf-8") as f:
            return json.load(f)
    except UnicodeDecodeError:
        raise InputError(path, "not UTF-8 text")
    except json.JSONDecodeError as e:
        raise InputError(path, f"not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})")
    except OSError as e:
        raise InputError(path, f"unreadable ({e.strerror})")


class Table:
    """A CSV file with a header: rows as dicts of strings, plus typed access."""

    def __init__(self, path, header, rows, lines):
        self.path = path
        self.header = header
        self.rows = rows
        self.lines = lines  # file line number of each row

    def __len__(self):
        return len(self.rows)

    def fail(self, k, what):
        raise InputError(self.path, f"line {self.lines[k]}: {what}")

    def number(self, k, col, finite=True):
        s = self.rows[k][col]
        try:
            v = float(s)
        except ValueError:
            self.fail(k, f"{col} = '{s}' is not a number")
        if finite and not math.isfinite(v):
            self.fail(k, f"{col} = '{s}' is not finite")
        return v

    def integer(self, k, col, minimum=None):
        s = self.rows[k][col]
        try:
            v = int(s)
        except ValueError:
            self.fail(k, f"{col} = '{s}' is not an integer")
        if minimum is not None and v < minimum:
            self.fail(k, f"{col} = {v} is below {minimum}")
        return v

    def choice(self, k, col, allowed):
        s = self.rows[k][col]
        if s not in allowed:
            self.fail(k, f"{col} = '{s}' is not one of {', '.join(allowed)}")
        return s

    def numbers(self, col, finite=True):
        return [self.number(k, col, finite) for k in range(len(self.rows))]


def read_csv(path, columns, allow_empty=False):
    """Read a CSV with a header line that has at least `columns`."""
    if not os.path.isfile(path):
        raise InputError(path, "missing")
    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            reader = csv.reader(f)
            try:
                header = next(reader)
            except StopIteration:
                raise InputError(path, "empty file (no header line)")
            header = [h.strip() for h in header]
            missing = [c for c in columns if c not in header]
            if missing:
                raise InputError(path, f"header lacks column(s) {', '.join(missing)}")
            if len(set(header)) != len(header):
                raise InputError(path, "header repeats a column name")
            rows, lines = [], []
            for rec in reader:
                if not rec or (len(rec) == 1 and not rec[0].strip()):
                    continue
                if len(rec) != len(header):
                    raise InputError(path, f"line {reader.line_num}: {len(rec)} fields, "
                                           f"header has {len(header)}")
                rows.append({h: v.strip() for h, v in zip(header, rec)})
                lines.append(reader.line_num)
    except UnicodeDecodeError:
        raise InputError(path, "not UTF-8 text")
    except csv.Error as e:
        raise InputError(path, f"malformed CSV ({e})")
    except OSError as e:
        raise InputError(path, f"unreadable ({e.strerror})")
    if not rows and not allow_empty:
        raise InputError(path, "no data rows")
    return Table(path, header, rows, lines)


def get(obj, path, keys, kind=None):
    """obj[keys[0]][keys[1]]...; InputError naming the key path when absent or mistyped."""
    cur = obj
    walked = []
    for k in keys:
        walked.append(str(k))
        if isinstance(k, int):
            ok = isinstance(cur, list) and -len(cur) <= k < len(cur)
        else:
            ok = isinstance(cur, dict) and k in cur
        if not ok:
            raise InputError(path, f"missing key {'.'.join(walked)}")
        cur = cur[k]
    if kind is not None:
        if kind is float:
            good = isinstance(cur, (int, float)) and not isinstance(cur, bool) and math.isfinite(cur)
        elif kind is int:
            good = isinstance(cur, int) and not isinstance(cur, bool)
        else:
            good = isinstance(cur, kind)
        if not good:
            name = {float: "a number", int: "an integer", list: "a list", dict: "an object",
                    str: "a string"}.get(kind, kind.__name__)
            raise InputError(path, f"{'.'.join(walked)} is not {name}")
    return cur


def polygon(obj, path, keys):
    """A list of [x, y] points (at least 2) at obj[keys...], as two lists."""
    pts = get(obj, path, keys, list)
    name = ".".join(str(k) for k in keys)
    xs, ys = [], []
    for p in pts:
        if (not isinstance(p, list) or len(p) < 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p[:2])
                or not all(math.isfinite(v) for v in p[:2])):
            raise InputError(path, f"{name} has a point that is not [x, y]")
        xs.append(float(p[0]))
        ys.append(float(p[1]))
    if len(xs) < 2:
        raise InputError(path, f"{name} has fewer than 2 points")
    return xs, ys


def simple_yaml_scalar(path, dotted):
    """The scalar at a dotted key of a block-style YAML file, as a string, or None.

    Enough for the resolved scenario files (nested mappings, two-space indentation, no
    flow style needed for the keys read here).
    """
    try:
        with open(path, "r", encoding="utf-8") as f:
            lines = f.read().splitlines()
    except UnicodeDecodeError:
        raise InputError(path, "not UTF-8 text")
    except OSError as e:
        raise InputError(path, f"unreadable ({e.strerror})")
    want = dotted.split(".")
    stack = []  # (indent, key)
    for line in lines:
        body = line.split(" #", 1)[0].rstrip() if not line.lstrip().startswith("#") else ""
        if not body.strip() or body.lstrip().startswith("- ") or ":" not in body:
            continue
        indent = len(body) - len(body.lstrip(" "))
        key, _, value = body.strip().partition(":")
        key = key.strip().strip("'\"")
        while stack and stack[-1][0] >= indent:
            stack.pop()
        stack.append((indent, key))
        if [k for _, k in stack] == want:
            value = value.strip().strip("'\"")
            return value if value else None
    return None


# ---------------------------------------------------------------------------------------
# Formatting

def fmt(v, digits=3):
    """A number for text: integers as integers, others with `digits` significant digits."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    if isinstance(v, int) or (isinstance(v, float) and v.is_integer() and abs(v) < 1e15):
        return str(int(v))
    return f"{v:.{digits}g}"


def fixed(v, decimals=3):
    if v is None or not math.isfinite(v):
        return "n/a"
    return f"{v:.{decimals}f}"


def percent(num, den):
    if den == 0:
        return "n/a"
    return f"{100.0 * num / den:.1f}%"


# ---------------------------------------------------------------------------------------
# Axes

def _plain(v, _pos=None):
    if v == 0:
        return "0"
    if abs(v) >= 1 and float(v).is_integer():
        return f"{int(v)}"
    return f"{v:g}"


def count_axis(ax):
    """A y axis for counts that may be zero: linear below 1, logarithmic above."""
    from matplotlib.ticker import FuncFormatter, SymmetricalLogLocator
    ax.set_yscale("symlog", linthresh=1.0, linscale=0.6)
    ax.yaxis.set_major_locator(SymmetricalLogLocator(linthresh=1.0, base=10))
    ax.yaxis.set_major_formatter(FuncFormatter(_plain))


def log_axis(axis, lo, hi):
    """A logarithmic axis for data in [lo, hi], labelled with plain numbers (at 1, 2 and 5
    times powers of ten when the range is short enough for them to fit)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    if axis is axis.axes.xaxis:
        axis.axes.set_xscale("log")
    else:
        axis.axes.set_yscale("log")
    decades = math.log10(hi / lo) if lo > 0 and hi > lo else 1.0
    subs = (1.0, 2.0, 5.0) if decades <= 2.2 else (1.0,)
    axis.set_major_locator(LogLocator(base=10, subs=subs))
    axis.set_major_formatter(FuncFormatter(_plain))
    axis.set_minor_formatter(NullFormatter())
