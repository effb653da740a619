#!/usr/bin/python3
"""Figure and table for one `mineloop sweep` output directory.

    /usr/bin/python3 results/plot_sweep.py DIR

Reads DIR/sweep.json and DIR/sweep.csv; writes DIR/sweep.png (recall, false positives and
degree accuracy against the swept parameter: mean over seeds, min-max spread as a band or
error bars, held out solid, in sample dashed) and DIR/sweep.md (the means per point).
With two parameters the x axis is the first and there is one line per value of the second;
with more, one column per parameter, each averaged over all the other parameters.
Exit code 2 with a one-line message when an input is missing or malformed; nothing is
written in that case.
"""

import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep the source tree clean
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402
from plotlib import InputError  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

PROG = "plot_sweep.py"
BASE_COLUMNS = ["item", "point", "seed_index", "seed", "observations", "pairs",
                "correct_pairs", "degree_accuracy", "position_error_median_m",
                "radius_error_median_m"]
RESULT_COLUMNS = ["held_out_recall", "held_out_false_positives", "in_sample_recall",
                  "in_sample_false_positives"]
NUMBER_COLUMNS = ["observations", "pairs", "correct_pairs", "degree_accuracy",
                  "position_error_median_m", "radius_error_median_m"] + RESULT_COLUMNS
STYLES = {"held_out": "-", "in_sample": "--"}
# The mapper fed by each run's first matcher, held out (newer sweep.csv files only; empty
# cells when the run had no mapper output).
LOC_COLUMNS = ["localization_truth_on_top", "localization_truth_posterior",
               "localization_false_merges", "localization_missed_merges",
               "localization_closures", "localization_closures_settled"]
LOC_COLOUR = "#1f77b4"
FALSE_MERGE_COLOUR = "#d62728"


# =======================================================================================
# Loading

def _value_key(v):
    """A comparable form of a parameter value from JSON or from a CSV cell."""
    if isinstance(v, bool):
        return ("s", "true" if v else "false")
    if isinstance(v, (int, float)):
        return ("n", float(v))
    if isinstance(v, str):
        s = v.strip()
        if s.lower() in ("true", "false"):
            return ("s", s.lower())
        try:
            f = float(s)
            if math.isfinite(f):
                return ("n", f)
        except ValueError:
            pass
        return ("s", s)
    return None


def _same(a, b):
    if a[0] != b[0]:
        return False
    if a[0] == "n":
        return a[1] == b[1] or abs(a[1] - b[1]) <= 1e-9 * max(abs(a[1]), abs(b[1]))
    return a[1] == b[1]


def _label(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return pl.fmt(float(v), 4)
    return str(v)


def load_spec(path):
    j = pl.read_json(path)
    if not isinstance(j, dict):
        raise InputError(path, "top level is not an object")
    spec = {"name": pl.get(j, path, ["name"], str),
            "base": str(j.get("base", "")),
            "seeds": pl.get(j, path, ["seeds"], int),
            "items": pl.get(j, path, ["items"], int),
            "parameters": []}
    params = pl.get(j, path, ["parameters"], list)
    if not params:
        raise InputError(path, "parameters is empty")
    for k, _ in enumerate(params):
        key = pl.get(j, path, ["parameters", k, "key"], str)
        values = pl.get(j, path, ["parameters", k, "values"], list)
        if not values:
            raise InputError(path, f"parameters.{k}.values is empty")
        keys = []
        for v in values:
            vk = _value_key(v)
            if vk is None:
                raise InputError(path, f"parameters.{k}.values holds a list or object")
            if any(_same(vk, o) for o in keys):
                raise InputError(path, f"parameters.{k}.values repeats {_label(v)}")
            keys.append(vk)
        if any(p["key"] == key for p in spec["parameters"]):
            raise InputError(path, f"parameter {key} appears twice")
        spec["parameters"].append({"key": key, "values": values, "keys": keys,
                                   "numeric": all(vk[0] == "n" for vk in keys)})
    if spec["seeds"] < 1:
        raise InputError(path, "seeds is below 1")
    if spec["items"] < 1:
        raise InputError(path, "items is below 1")
    return spec


def _localization_cells(t, k, r, present):
    """The mapper's cells of row k into r (nan when empty, failed or not in the file)."""
    for c in LOC_COLUMNS:
        cell = t.rows[k][c].lower() if present else ""
        if not r["ok"] or cell in ("", "nan"):
            r[c] = math.nan
            continue
        r[c] = t.number(k, c)
        if r[c] < 0:
            t.fail(k, f"{c} = {r[c]} is negative")
    if r["localization_truth_on_top"] not in (0.0, 1.0) and not math.isnan(
            r["localization_truth_on_top"]):
        t.fail(k, f"localization_truth_on_top = {r['localization_truth_on_top']} is not 0 or 1")
    if r["localization_truth_posterior"] > 1 + 1e-6:
        t.fail(k, f"localization_truth_posterior = {r['localization_truth_posterior']} is "
                  f"above 1")
    if r["localization_closures_settled"] > r["localization_closures"]:
        t.fail(k, "localization_closures_settled is above localization_closures")


def has_localization(rows):
    """The sweep carries the mapper's results (the columns exist and are not all empty)."""
    return any(not math.isnan(r["localization_truth_on_top"]) for r in rows)


def load_rows(path, spec):
    stages = []
    for proto in pl.PROTOCOLS:
        for st in pl.STAGES:
            stages += [f"{proto}_{st}_correct", f"{proto}_{st}_incorrect"]
    pkeys = [p["key"] for p in spec["parameters"]]
    t = pl.read_csv(path, BASE_COLUMNS + pkeys + stages + RESULT_COLUMNS)
    present = [c for c in LOC_COLUMNS if c in t.header]
    if present and len(present) != len(LOC_COLUMNS):
        raise InputError(path, "header lacks column(s) " +
                         ", ".join(c for c in LOC_COLUMNS if c not in present))
    present = bool(present)
    rows = []
    seen = set()
    for k in range(len(t)):
        item = t.integer(k, "item", 0)
        if item >= spec["items"]:
            t.fail(k, f"item {item} is not below items = {spec['items']} of sweep.json")
        if item in seen:
            t.fail(k, f"item {item} appears twice")
        seen.add(item)
        r = {"item": item, "point": t.integer(k, "point", 0),
             "seed_index": t.integer(k, "seed_index", 0), "index": []}
        for p in spec["parameters"]:
            vk = _value_key(t.rows[k][p["key"]])
            idx = next((n for n, o in enumerate(p["keys"]) if _same(vk, o)), None)
            if idx is None:
                t.fail(k, f"{p['key']} = '{t.rows[k][p['key']]}' is not one of the values "
                          f"in sweep.json")
            r["index"].append(idx)
        # A run whose pipeline failed has status "failed: ..." and empty result cells.
        r["status"] = t.rows[k].get("status", "ok") or "ok"
        r["ok"] = r["status"] == "ok"
        for c in NUMBER_COLUMNS + stages:
            # An empty cell or nan (a failed run, a protocol not run, recall without correct
            # pairs) is no value.
            cell = t.rows[k][c].lower()
            if not r["ok"] or cell in ("", "nan"):
                r[c] = math.nan
            else:
                r[c] = t.number(k, c)
                if r[c] < 0:
                    t.fail(k, f"{c} = {r[c]} is negative")
        _localization_cells(t, k, r, present)
        rows.append(r)
    points = {}
    for k, r in enumerate(rows):
        p = points.setdefault(r["point"], r["index"])
        if p != r["index"]:
            t.fail(k, f"point {r['point']} has other parameter values than on an earlier row")
    return rows


# =======================================================================================
# Statistics

def stats(values):
    v = np.array([x for x in values if not math.isnan(x)], dtype=float)
    if not len(v):
        return (math.nan, math.nan, math.nan, 0)
    return (float(np.mean(v)), float(np.min(v)), float(np.max(v)), len(v))


def group(rows, fixed):
    """Rows whose parameter indices match `fixed` ({parameter number: value index})."""
    return [r for r in rows if all(r["index"][p] == v for p, v in fixed.items())]


# =======================================================================================
# Figure

def _x_positions(param):
    if param["numeric"]:
        return [vk[1] for vk in param["keys"]]
    return list(range(len(param["values"])))


def _setup_x(ax, param):
    xs = _x_positions(param)
    if param["numeric"]:
        pos = [x for x in xs if x > 0]
        if len(pos) >= 2 and max(pos) / min(pos) >= 50:
            if min(xs) <= 0:
                ax.set_xscale("symlog", linthresh=min(pos), linscale=0.5)
            else:
                ax.set_xscale("log")
        ax.set_xticks(xs)
        ax.set_xticklabels([_label(v) for v in param["values"]], rotation=30 if len(xs) > 6
                           else 0)
        ax.minorticks_off()
    else:
        ax.set_xticks(xs)
        ax.set_xticklabels([_label(v) for v in param["values"]])
        ax.set_xlim(-0.5, len(xs) - 0.5)


def _draw(ax, xs, st, colour, style, band, label):
    x = np.array(xs, dtype=float)
    mean = np.array([s[0] for s in st])
    lo = np.array([s[1] for s in st])
    hi = np.array([s[2] for s in st])
    ok = ~np.isnan(mean)
    if not ok.any():
        return
    if band:
        ax.plot(x[ok], mean[ok], color=colour, linestyle=style, marker="o", markersize=4,
                linewidth=1.6, label=label, zorder=3)
        ax.fill_between(x[ok], lo[ok], hi[ok], color=colour, alpha=0.15, linewidth=0, zorder=2)
    else:
        ax.errorbar(x[ok], mean[ok], yerr=[mean[ok] - lo[ok], hi[ok] - mean[ok]], color=colour,
                    linestyle=style, marker="o", markersize=4, linewidth=1.4, capsize=3,
                    elinewidth=0.9, label=label, zorder=3)


def _draw_localization(ax, xs, rows, lines, pc, band, key):
    """The mapper's panel: the share of seeds with the true map on top (left axis) and the
    false merges (right axis), one pair of lines per line of the other panels."""
    twin = ax.twinx()
    twin.grid(False)
    for fixed, colour, lname in lines:
        groups = [group(rows, {**fixed, pc: v}) for v in range(len(xs))]
        share = [stats([r["localization_truth_on_top"] for r in g]) for g in groups]
        share = [(m, m, m, n) for m, _, _, n in share]  # a share has no spread to show
        _draw(ax, xs, share, colour if lname else LOC_COLOUR, "-", band, lname)
        merges = [stats([r["localization_false_merges"] for r in g]) for g in groups]
        _draw(twin, xs, merges, colour if lname else FALSE_MERGE_COLOUR, ":", band, None)
    top = max([1.0] + [r["localization_false_merges"] for r in rows
                       if not math.isnan(r["localization_false_merges"])])
    ax.set_ylim(-0.02, 1.05)
    twin.set_ylim(-0.02 * top, 1.05 * top)  # zero level with the share's zero
    ax.set_ylabel("share of seeds with the true map on top")
    twin.set_ylabel("false merges (pairs of arrivals)")
    ax.set_title(f"Mapper (first matcher, held out): true map on top and false merges "
                 f"against {key}")
    single = lines[0][2] is None
    handles = [Line2D([], [], color=LOC_COLOUR if single else "black", linestyle="-",
                      marker="o", markersize=4, label="true map on top (share, left)"),
               Line2D([], [], color=FALSE_MERGE_COLOUR if single else "black", linestyle=":",
                      marker="o", markersize=4, label="false merges (mean, right)")]
    ax.legend(handles=handles, loc="center left", fontsize=7.5)


def fig_sweep(spec, rows):
    params = spec["parameters"]
    if len(params) <= 2:
        columns = [0]
    else:
        columns = list(range(len(params)))
    ncol = len(columns)
    loc = has_localization(rows)
    nrow, heights = (4, [3, 3, 1.8, 2.6]) if loc else (3, [3, 3, 1.8])
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.6 * ncol + 1.2, 9.4 + 3.0 * loc),
                             squeeze=False, gridspec_kw={"height_ratios": heights},
                             layout="constrained")
    for c, pc in enumerate(columns):
        param = params[pc]
        xs = _x_positions(param)
        if len(params) == 2:
            other = params[1]
            cmap = plt.get_cmap("viridis")
            n = len(other["values"])
            lines = [({1: m}, cmap(0.1 + 0.75 * m / max(n - 1, 1)),
                      f"{other['key']} = {_label(other['values'][m])}") for m in range(n)]
        else:
            lines = [({}, pl.PROTOCOL_COLOURS["held_out"], None)]
        band = len(lines) == 1 and param["numeric"]
        for fixed, colour, lname in lines:
            for r_ax, metric in [(0, "recall"), (1, "false_positives")]:
                for proto in pl.PROTOCOLS:
                    st = [stats([r[f"{proto}_{metric}"] for r in group(rows, {**fixed, pc: v})])
                          for v in range(len(xs))]
                    col = colour if lines[0][2] is not None else pl.PROTOCOL_COLOURS[proto]
                    _draw(axes[r_ax, c], xs, st, col, STYLES[proto], band,
                          f"{pl.PROTOCOL_LABELS[proto]}" + (f", {lname}" if lname else ""))
            st = [stats([r["degree_accuracy"] for r in group(rows, {**fixed, pc: v})])
                  for v in range(len(xs))]
            _draw(axes[2, c], xs, st, colour if lname else "#444444", "-", band,
                  lname or "degree accuracy")
        if loc:
            _draw_localization(axes[3, c], xs, rows, lines, pc, band, param["key"])
        for r_ax in range(nrow):
            _setup_x(axes[r_ax, c], param)
        axes[0, c].set_ylabel("recall (correct pairs accepted / all correct)")
        axes[1, c].set_ylabel("false positives (incorrect pairs accepted)")
        axes[2, c].set_ylabel("degree accuracy")
        axes[nrow - 1, c].set_xlabel(param["key"] + ("" if len(params) <= 2 else
                                              " (mean over the other parameters)"))
        axes[0, c].set_title(f"Recall after the classifier against {param['key']}")
        axes[1, c].set_title(f"False positives after the classifier against {param['key']}")
        axes[2, c].set_title("Detected node degree right (fraction of observations)")
        top = max([1.0] + [r[f"{p}_false_positives"] for r in rows for p in pl.PROTOCOLS
                           if not math.isnan(r[f"{p}_false_positives"])])
        axes[0, c].set_ylim(-0.02, 1.05)
        axes[1, c].set_ylim(0, top * 1.1)
        axes[2, c].set_ylim(min([0.9] + [r["degree_accuracy"] for r in rows
                                         if not math.isnan(r["degree_accuracy"])]) - 0.05, 1.02)
        if len(lines) > 1:
            handles = [Line2D([], [], color=col, linewidth=2, label=name)
                       for _, col, name in lines]
            handles += [Line2D([], [], color="black", linestyle=STYLES[p],
                               label=pl.PROTOCOL_LABELS[p]) for p in pl.PROTOCOLS]
            axes[0, c].legend(handles=handles, loc="lower left", fontsize=7.5)
        else:
            axes[0, c].legend(loc="lower left")
    if len(params) <= 2:
        spread = "band" if len(params) == 1 and params[0]["numeric"] else "error bars"
        how = f"mean over the seeds, min-max over the seeds as {spread}"
    else:
        how = ("mean over all runs with that value, min-max over them as band (numeric) or "
               "error bars")
    failed = sum(1 for r in rows if not r["ok"])
    runs = f"{len(rows)} runs" + (f" ({failed} failed, left out)" if failed else "")
    fig.suptitle(f"Sweep '{spec['name']}': {runs}, {spec['seeds']} seed(s) per point\n"
                 f"{how}; held out solid, in sample dashed", fontsize=11)
    return fig


# =======================================================================================
# sweep.md

LOC_HEADER = ["true map on top", "truth posterior", "false merges", "missed merges",
              "closures settled"]


def _localization_md(g):
    """The mapper's cells of one point: seeds with the true map on top of the seeds with
    mapper output, then means over those seeds."""
    on = [r["localization_truth_on_top"] for r in g
          if not math.isnan(r["localization_truth_on_top"])]
    if not on:
        return ["n/a"] * len(LOC_HEADER)

    def m(col, digits):
        return pl.fixed(stats([r[col] for r in g])[0], digits)
    return [f"{int(sum(on))} of {len(on)}", m("localization_truth_posterior", 3),
            m("localization_false_merges", 1), m("localization_missed_merges", 1),
            f"{m('localization_closures_settled', 1)} of {m('localization_closures', 1)}"]


def write_md(d, spec, rows):
    params = spec["parameters"]
    loc = has_localization(rows)
    L = [f"# Sweep: {spec['name']}", ""]
    desc = "; ".join(f"`{p['key']}` over {', '.join(_label(v) for v in p['values'])}"
                     for p in params)
    L.append(f"Base scenario `{spec['base']}`; {desc}; {spec['seeds']} seed(s) per point; "
             f"{len(rows)} of {spec['items']} items present, "
             f"{sum(1 for r in rows if not r['ok'])} of them failed. Recall is the fraction of the "
             f"correct pairs still accepted after the classifier; false positives are the "
             f"incorrect pairs accepted. Held out is trained on other mines, in sample on the "
             f"test mine itself (as the paper did).")
    if loc:
        L[-1] += (" The mapper is fed by each run's first matcher, held out: true map on top "
                  "counts the seeds whose most probable final map groups the arrivals exactly "
                  "by their true junctions; the truth posterior is the probability the mapper "
                  "gives the true map; false and missed merges are pairs of arrivals wrongly "
                  "put at one place or at different places; closures settled are the revisits "
                  "the best map placed right from some arrival on, of all revisits.")
    L.append("")
    L.append("![sweep](sweep.png)")
    L.append("")
    L.append("Means over the seeds of each point:")
    L.append("")
    header = (["point"] + [f"`{p['key']}`" for p in params] +
              ["runs ok", "observations", "correct pairs", "degree accuracy",
               "position error median (m)", "radius error median (m)",
               "held-out recall", "held-out false positives",
               "in-sample recall", "in-sample false positives"] + (LOC_HEADER if loc else []))
    L.append("| " + " | ".join(header) + " |")
    L.append("|" + "|".join(["---:"] * len(header)) + "|")
    points = sorted({r["point"] for r in rows})
    for pt in points:
        g = [r for r in rows if r["point"] == pt]
        idx = g[0]["index"]

        def m(col, digits=3):
            s = stats([float(r[col]) for r in g])
            return pl.fixed(s[0], digits)
        cells = ([str(pt)] + [_label(p["values"][i]) for p, i in zip(params, idx)] +
                 [f"{sum(1 for r in g if r['ok'])} of {len(g)}", m("observations", 1), m("correct_pairs", 1),
                  m("degree_accuracy"), m("position_error_median_m"),
                  m("radius_error_median_m"), m("held_out_recall"),
                  m("held_out_false_positives", 1), m("in_sample_recall"),
                  m("in_sample_false_positives", 1)] + (_localization_md(g) if loc else []))
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    failed = [r for r in rows if not r["ok"]]
    if failed:
        L.append("Failed runs (left out of the means and the figure):")
        L.append("")
        for r in sorted(failed, key=lambda r: r["item"]):
            L.append(f"- item {r['item']} (point {r['point']}, seed index {r['seed_index']}): "
                     f"{r['status']}")
        L.append("")
    pl.write_text(os.path.join(d, "sweep.md"), "\n".join(L))


def main(argv):
    if len(argv) != 1:
        print(f"usage: {PROG} DIR  (DIR: the output directory of mineloop sweep)",
              file=sys.stderr)
        return 2
    d = argv[0]
    pl.require_dir(d)
    pl.setup_style()
    spec = load_spec(os.path.join(d, "sweep.json"))
    rows = load_rows(os.path.join(d, "sweep.csv"), spec)
    pl.save_png(fig_sweep(spec, rows), os.path.join(d, "sweep.png"))
    write_md(d, spec, rows)
    return 0


if __name__ == "__main__":
    pl.run_main(PROG, main)
