"""The mapper's part of a report: for every graded matcher, how the multi-hypothesis
topological mapper fed by its held-out pairs did (localization.csv per matcher, the
`localization` objects of summary.json, written by the C++ side). Used by plot_report.py;
a run without mapper output (an older run) has none of it.

Node positions on the map figure come from the data set's truth (report/nodes.csv): this is
grading, the mapper never saw them.
"""

import math
import os

import numpy as np

import plotlib as pl
from plot_matchers import COLOURS
from plotlib import InputError

import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Patch, Polygon

# The columns of localization.csv (results/localization_files.cpp); read by name.
COLUMNS = ["arrival", "id", "degree", "live_hypotheses", "branches", "contradictions",
           "pruned", "edge_dropped", "truth_rank", "truth_posterior", "top_place",
           "true_place", "top_right", "final_place"]
COUNT_KEYS = ["truth_rank", "false_merges", "missed_merges", "places", "true_places",
              "arrivals_placed_right", "edges_dropped", "max_live_hypotheses", "closures",
              "closures_settled"]
FALSE_MERGE = "#d62728"
MISSED_MERGE = "#ff7f0e"
RIGHT = "#2ca02c"


# =======================================================================================
# Loading

def _order(summary):
    """The matchers in summary.json's order, the run's first matcher first."""
    names = list(summary.get("matchers", {}) if isinstance(summary.get("matchers"), dict)
                 else [])
    first = summary.get("matcher")
    if isinstance(first, str) and first in names:
        names.remove(first)
        names.insert(0, first)
    return names


def _id_or_none(obj, path, keys):
    v = pl.get(obj, path, keys)
    if v is not None and (not isinstance(v, int) or isinstance(v, bool)):
        raise InputError(path, f"{'.'.join(keys)} is neither an observation id nor null")
    return v


def _summary_object(summary, path, keys):
    """The checked `localization` object at summary[keys...]."""
    out = {"truth_on_top": pl.get(summary, path, keys + ["truth_on_top"], bool),
           "truth_posterior": float(pl.get(summary, path, keys + ["truth_posterior"], float)),
           "file": pl.get(summary, path, keys + ["file"], str)}
    if not -1e-6 <= out["truth_posterior"] <= 1 + 1e-6:
        raise InputError(path, f"{'.'.join(keys)}.truth_posterior is outside [0, 1]")
    for k in COUNT_KEYS:
        out[k] = pl.get(summary, path, keys + [k], int)
    for k in ("truth_lost_at", "truth_contradicted_at"):
        out[k] = _id_or_none(summary, path, keys + [k])
    settle = pl.get(summary, path, keys + ["arrivals_to_settle"], dict)
    for k in ("mean", "max"):
        out[f"settle_{k}"] = (float(pl.get(summary, path, keys + ["arrivals_to_settle", k],
                                           float)) if k in settle else None)
    arrivals = pl.get(summary, path, keys).get("arrivals")
    out["arrivals"] = arrivals if isinstance(arrivals, int) else None
    name = out["file"]
    if not name or os.path.isabs(name) or ".." in name.replace("\\", "/").split("/"):
        raise InputError(path, f"{'.'.join(keys)}.file '{name}' is not a path inside the run")
    return out


def _read_rows(path):
    """localization.csv: one row per arrival, in arrival order, places naming ids in it."""
    t = pl.read_csv(path, COLUMNS)
    rows = []
    for k in range(len(t)):
        r = {c: t.integer(k, c, 0) for c in COLUMNS if c != "truth_posterior"}
        r["truth_posterior"] = t.number(k, "truth_posterior")
        if r["arrival"] != k:
            t.fail(k, f"arrival = {r['arrival']}, expected {k} (rows in arrival order)")
        if not -1e-6 <= r["truth_posterior"] <= 1 + 1e-6:
            t.fail(k, f"truth_posterior = {r['truth_posterior']} is outside [0, 1]")
        for c in ("top_right", "edge_dropped"):
            if r[c] not in (0, 1):
                t.fail(k, f"{c} = {r[c]} is not 0 or 1")
        rows.append(r)
    ids = {r["id"] for r in rows}
    if len(ids) != len(rows):
        raise InputError(path, "an observation id appears twice")
    for k, r in enumerate(rows):
        for c in ("top_place", "true_place", "final_place"):
            if r[c] not in ids:
                t.fail(k, f"{c} = {r[c]} is not the id of an arrival of this file")
    return rows


def _entry(run_dir, summary, keys, name):
    path = os.path.join(run_dir, "summary.json")
    s = _summary_object(summary, path, keys)
    csv_path = os.path.join(run_dir, s["file"])
    rows = _read_rows(csv_path)
    if s["arrivals"] is not None and s["arrivals"] != len(rows):
        raise InputError(csv_path, f"{len(rows)} arrivals, but {'.'.join(keys)}.arrivals of "
                                   f"{path} is {s['arrivals']}")
    return {"name": name, "summary": s, "rows": rows}


def _check_name(run_dir, name):
    """A matcher name becomes part of a figure's file name."""
    if not name or not all(c.isalnum() or c in "_-" for c in name):
        raise InputError(os.path.join(run_dir, "summary.json"),
                         f"matcher name '{name}' is not a plain name")


def load(run_dir, summary):
    """Per matcher with mapper output, {name, rows, summary}; None when the run has none."""
    if not isinstance(summary, dict):
        return None
    out = []
    for name in _order(summary):
        _check_name(run_dir, name)
        held = summary["matchers"][name]
        held = held.get("held_out") if isinstance(held, dict) else None
        if isinstance(held, dict) and "localization" in held:
            out.append(_entry(run_dir, summary, ["matchers", name, "held_out", "localization"],
                              name))
    if not out and isinstance(summary.get("localization"), dict):
        # A summary without per-matcher objects (`mineloop localize`): the one at the top.
        name = summary.get("matcher") if isinstance(summary.get("matcher"), str) else "mapper"
        _check_name(run_dir, name)
        out.append(_entry(run_dir, summary, ["localization"], name))
    return out or None


def check_nodes(data, path, nodes):
    """Every arrival has a node in report/nodes.csv (`path`), where the map figure puts it."""
    ids = {n["id"] for n in nodes}
    for m in data:
        for r in m["rows"]:
            if r["id"] not in ids:
                raise InputError(path, f"no node for observation id {r['id']}, an arrival of "
                                       f"{m['summary']['file']}")


# =======================================================================================
# Figures

def fig_hypotheses(data):
    """Live hypotheses and the rank of the true map over the arrivals, per matcher."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9.0, 6.8), sharex=True,
                                      layout="constrained")
    n = max(len(m["rows"]) for m in data)
    live_hi = max(max(r["live_hypotheses"] for r in m["rows"]) for m in data)
    rank_hi = max([1] + [r["truth_rank"] for m in data for r in m["rows"]])
    gone = rank_hi * 2.0  # where the "not held" rows start, beyond every rank
    for k, m in enumerate(data):
        colour, lw = COLOURS[k % len(COLOURS)], max(2.6 - 0.45 * k, 0.9)
        x = np.array([r["arrival"] for r in m["rows"]])
        top.plot(x, [max(r["live_hypotheses"], 1) for r in m["rows"]], color=colour, lw=lw,
                 drawstyle="steps-mid", label=m["name"])
        rank = np.array([r["truth_rank"] or math.nan for r in m["rows"]], dtype=float)
        # Small markers keep a rank held at a single arrival between gaps visible.
        bottom.plot(x, rank, color=colour, lw=lw, drawstyle="steps-mid", marker="o",
                    markersize=2, label=m["name"])
        lost = np.isnan(rank)
        if lost.any():  # a row of its own per matcher, so none hides another
            bottom.plot(x[lost], np.full(lost.sum(), gone * 1.12 ** k), "x", color=colour,
                        markersize=5, markeredgewidth=1.4)
    pl.log_axis(top.yaxis, 1, max(live_hi, 2))
    top.set_ylim(0.8, max(live_hi, 2) * 1.5)
    top.set_ylabel("live hypotheses (log scale)")
    top.set_title("Hypotheses the mapper holds after each arrival")
    top.legend(loc="upper left", ncol=min(len(data), 5))
    _rank_axis(bottom, rank_hi, gone, len(data))
    bottom.set_xlim(-0.5, n - 0.5)
    return fig


def _rank_axis(ax, rank_hi, gone, rows):
    """Ranks 1..rank_hi on a log scale, best on top, then `rows` rows of "not held" from
    `gone` on."""
    pl.log_axis(ax.yaxis, 1, gone)
    ax.axhline(math.sqrt(rank_hi * gone), color="#bbbbbb", lw=0.8, ls="--")
    ticks = [t for t in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000) if t <= rank_hi]
    ax.set_yticks(ticks + [gone * 1.12 ** ((rows - 1) / 2)],
                  [str(t) for t in ticks] + ["not held"])
    ax.minorticks_off()
    ax.set_ylim(0.8, gone * 1.12 ** rows * 1.3)
    ax.invert_yaxis()
    ax.set_ylabel("rank of the true map (1: best)")
    ax.set_xlabel("arrival (node observations in survey order)")
    ax.set_title("Where the true map stands (x: not among the live hypotheses)")


def _groups(rows, key):
    out = {}
    for r in rows:
        out.setdefault(r[key], []).append(r)
    return out


def merge_counts(rows):
    """False and missed merges of the final map in pairs of arrivals, as the grading counts
    them (for a figure drawn without a summary object)."""
    false = missed = 0
    for k, a in enumerate(rows):
        for b in rows[:k]:
            merged, same = a["final_place"] == b["final_place"], a["true_place"] == b["true_place"]
            false += merged and not same
            missed += same and not merged
    return false, missed


def _draw_plan(ax, plan):
    """The plan as plot_report.py's map draws it, in lighter colours so the map stands out."""
    bx, by = plan["boundary"]
    ax.add_patch(Polygon(np.column_stack([bx, by]), closed=True, facecolor="#f7f4ee",
                         edgecolor="#000000", linewidth=1.0, zorder=0))
    for px, py in plan["pillars"]:
        ax.add_patch(Polygon(np.column_stack([px, py]), closed=True, facecolor="#cfcfcf",
                             edgecolor="#8a8a8a", linewidth=0.5, zorder=1))
    for px, py in plan["falls"]:
        ax.add_patch(Polygon(np.column_stack([px, py]), closed=True, facecolor="#e3cdb4",
                             edgecolor="#a0805c", hatch="xxx", linewidth=0.5, zorder=1))
    for kind, geo in plan["clutter"]:
        if kind == "poly":
            ax.add_patch(Polygon(np.column_stack(geo), closed=True, facecolor="#a89274",
                                 edgecolor="none", zorder=2))
        else:
            ax.add_patch(plt.Circle(geo[:2], geo[2], facecolor="#a89274", edgecolor="none",
                                    zorder=2))
    for cx, cy in plan["corridors"]:
        ax.plot(cx, cy, color="#b48cc4", linewidth=1.0, linestyle=(0, (4, 3)), zorder=3)
    for jn in plan["junctions"]:
        ax.annotate(f"J{jn['id']}", (jn["x"], jn["y"]), xytext=(8, 6), color="#7a5a8a",
                    textcoords="offset points", fontsize=7, zorder=9)


def _frame(plan, title):
    """A figure shaped like the mine, with room for a legend below."""
    bx, by = plan["boundary"]
    w, h = max(bx) - min(bx), max(by) - min(by)
    width = 10.0
    ax_h = min(max(width * 0.86 * h / max(w, 1e-6), 3.0), 10.0)
    total_h = ax_h + 1.6
    fig = plt.figure(figsize=(width, total_h))
    ax = fig.add_axes([0.07, 1.1 / total_h, 0.88, ax_h / total_h])
    ax.grid(False)
    pad = 0.03 * max(w, h)
    ax.set_xlim(min(bx) - pad, max(bx) + pad)
    ax.set_ylim(min(by) - pad, max(by) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, mine frame)")
    ax.set_ylabel("y (m, mine frame)")
    ax.set_title(title)
    return fig, ax


def _draw_final_map(ax, rows, pos):
    """Arrival dots, false merges as red lines, split junctions as orange rings; returns the
    counts of places drawn green, red and split."""
    places, junctions = _groups(rows, "final_place"), _groups(rows, "true_place")
    split = {j for j, g in junctions.items() if len({r["final_place"] for r in g}) > 1}
    merged = {p for p, g in places.items() if len({r["true_place"] for r in g}) > 1}
    for k, p in enumerate(sorted(merged)):
        # Arcs, not straight lines: junctions of a mine lie in rows, and a straight line
        # from the first junction of a place to a far one would pass over those between.
        hub = places[p][0]["true_place"]
        for j in sorted({r["true_place"] for r in places[p]} - {hub}):
            ax.add_patch(FancyArrowPatch(pos[hub], pos[j], arrowstyle="-", color=FALSE_MERGE,
                                         connectionstyle=f"arc3,rad={0.2 + 0.1 * (k % 3)}",
                                         lw=1.6, alpha=0.85, zorder=6))
    for j in sorted(split):
        n = len({r["final_place"] for r in junctions[j]})
        ax.annotate(f"{n} places", pos[j], xytext=(8, -12), textcoords="offset points",
                    fontsize=7, color=MISSED_MERGE, zorder=9)
    for r in rows:
        x, y = pos[r["id"]]
        right = r["final_place"] not in merged and r["true_place"] not in split
        ax.plot([x], [y], "o", markersize=7 if right else 4.5, zorder=8,
                markerfacecolor=RIGHT if right else "black", markeredgecolor="black",
                markeredgewidth=0.5)
        if r["true_place"] in split:
            ax.plot([x], [y], "o", markersize=13, markerfacecolor="none",
                    markeredgecolor=MISSED_MERGE, markeredgewidth=1.6, zorder=7)
    right = sum(1 for p, g in places.items() if p not in merged
                and not any(r["true_place"] in split for r in g))
    return right, len(merged), len(split)


def _n(count, noun):
    return f"{count} {noun}" + ("" if count == 1 else "s")


def fig_map(plan, nodes, rows, name, summary=None):
    """The best final map over the mine plan; counts from `summary` (the matcher's
    localization object) when given, else counted from the rows."""
    pos = {n["id"]: (n["true_x"], n["true_y"]) for n in nodes}  # check_nodes: all there
    if summary is not None:
        false, missed = summary["false_merges"], summary["missed_merges"]
    else:
        false, missed = merge_counts(rows)
    places = len({r["final_place"] for r in rows})
    true_places = len({r["true_place"] for r in rows})
    fig, ax = _frame(plan, f"{name}: the best final map, {places} places for {true_places} "
                           f"junctions visited; {false} false and {missed} missed merges "
                           f"(pairs of arrivals)")
    _draw_plan(ax, plan)
    right, merged, split = _draw_final_map(ax, rows, pos)
    handles = [
        Patch(facecolor="#cfcfcf", edgecolor="#8a8a8a", label="pillar"),
        Line2D([], [], color="#b48cc4", linestyle=(0, (4, 3)), label="truth corridor"),
        Line2D([], [], marker="o", markersize=7, markerfacecolor=RIGHT, markeredgecolor="black",
               linestyle="none", label=f"arrival in a right place ({_n(right, 'place')})"),
        Line2D([], [], marker="o", markersize=4.5, markerfacecolor="black",
               markeredgecolor="black", linestyle="none",
               label="arrival in a wrong place"),
        Line2D([], [], color=FALSE_MERGE, lw=1.6,
               label=f"false merge: one place, different junctions ({_n(merged, 'place')})"),
        Line2D([], [], marker="o", markersize=11, markerfacecolor="none",
               markeredgecolor=MISSED_MERGE, markeredgewidth=1.6, linestyle="none",
               label=f"missed merge: one junction split ({_n(split, 'junction')})"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False,
               bbox_to_anchor=(0.5, 0.005))
    return fig


# =======================================================================================
# report.md

def _prob(p):
    if p == 0:
        return "0"
    return f"{p:.1e}" if p < 1e-3 else f"{p:.4f}"


def _at(v):
    return "never" if v is None else f"observation {v}"


def markdown(data):
    """The table of the mapper's results per matcher and what its columns mean."""
    header = ["matcher", "true map on top", "its rank", "its posterior", "false merges",
              "missed merges", "places / true places", "loop closures settled",
              "arrivals to settle (mean / max)", "truth lost at", "truth contradicted at"]
    L = ["| " + " | ".join(header) + " |",
         "|" + "|".join(["---"] * 2 + ["---:"] * (len(header) - 4) + ["---"] * 2) + "|"]
    for m in data:
        s = m["summary"]
        settle = ("n/a" if s["settle_mean"] is None
                  else f"{pl.fmt(s['settle_mean'])} / {pl.fmt(s['settle_max'])}")
        cells = [m["name"], "yes" if s["truth_on_top"] else "no",
                 str(s["truth_rank"]) if s["truth_rank"] else "not held",
                 _prob(s["truth_posterior"]), str(s["false_merges"]), str(s["missed_merges"]),
                 f"{s['places']} / {s['true_places']}",
                 f"{s['closures_settled']} / {s['closures']}", settle,
                 _at(s["truth_lost_at"]), _at(s["truth_contradicted_at"])]
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    L.append("Each matcher's held-out pairs feed the mapper, which tracks every consistent "
             "topological map of the arrivals; at the end, the true map is on top when the "
             "most probable map groups the arrivals exactly by their true junctions, its rank "
             "is its place among the live hypotheses (not held: pruned or contradicted) and "
             "its posterior the probability the mapper gives it; false and missed merges are "
             "the pairs of arrivals the best final map puts at one place although they are "
             "at different junctions, or at different places although they are at one; a "
             "loop closure (a revisit) is settled when, from some arrival on, the best map "
             "always puts it with exactly its earlier visits, and arrivals to settle counts "
             "the arrivals that took; the truth is lost where the true map first left the "
             "hypotheses and contradicted where what was sensed first rules it out.")
    L.append("")
    return L
