#!/usr/bin/python3
"""Scaling figure and table of a ladder of mine sizes (`mineloop sweep scenarios/scale/...`).

    /usr/bin/python3 results/plot_scaling.py DIR [--baseline DIR2] [-o OUT]

DIR (and DIR2, the same ladder without retrieval) are `mineloop sweep` output directories of
a zip sweep over mine sizes. Reads each item file (DIR/items/item_NNNN.json: junctions, the
held-out funnel, wall times and peak memory per stage) and DIR/sweep.csv; writes to OUT
(default DIR) scaling.png (log-log: wall time and peak memory of each stage against the
number of junctions, with the exponent of a least-squares line through each stage's points)
and scaling.md (the table, the exponents, and the matcher's recall and false positives
against the mine size). Exit code 2 with a one-line message when an input is missing or
malformed; nothing is written in that case.
"""

import glob
import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep the source tree clean
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402
from plotlib import InputError  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402

PROG = "plot_scaling.py"
# The stages of `mineloop run`: (key, label, where in summary.json's timing_s, where its peak
# memory is in timing_s.peak_rss_mb). Training runs on mines of a fixed size, so it is apart
# from matching the test mine (held out: prepare, degree and radius, retrieval, 2D, 3D).
STAGES = [("generation", "generation", ["generation"], "generation"),
          ("survey", "survey", ["survey"], "survey"),
          ("training_surveys", "training surveys (fixed size)", ["training_surveys"],
           "training_surveys"),
          ("train", "training (fixed size)", ["held_out", "train"], None),
          ("match", "matching the test mine", ["held_out", "match_total"], "matching"),
          ("mapper", "mapper", ["localization_total"], "localization")]


def dig(obj, keys):
    for k in keys:
        if not isinstance(obj, dict) or k not in obj:
            return None
        obj = obj[k]
    return float(obj) if isinstance(obj, (int, float)) else None


def exponent(sizes, values):
    """Slope of log(value) against log(size), least squares; None below two usable points."""
    pts = [(math.log(s), math.log(v)) for s, v in zip(sizes, values) if s > 0 and v and v > 0]
    if len(pts) < 2 or len({p[0] for p in pts}) < 2:
        return None
    x, y = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def load_ladder(d):
    pl.require_dir(d)
    files = sorted(glob.glob(os.path.join(d, "items", "item_*.json")))
    if not files:
        raise InputError(os.path.join(d, "items"), "no item files (run the sweep first)")
    rungs = []
    for f in files:
        j = pl.read_json(f)
        if "junctions" not in j:
            raise InputError(f, "no \"junctions\": the item failed or comes from an older sweep")
        t = j.get("timing_s", {})
        peak = t.get("peak_rss_mb", {})
        funnel = j.get("funnels", {}).get("held_out")
        if funnel is None:
            raise InputError(f, "no held-out funnel")
        rows = {r["stage"]: r for r in funnel}
        for need in ("original", "radius", "mse2d", "classifier"):
            if need not in rows:
                raise InputError(f, f"the held-out funnel has no \"{need}\" row")
        loc = t.get("localization", {})
        first = next(iter(loc.values()), {}) if isinstance(loc, dict) else {}
        # Item files of older binaries lack "observations" and "localization": the first is
        # the N of the funnel's N (N - 1) ordered pairs, the second the row's column
        # localization_truth_on_top (the sixth from the end, sweep.cpp's header()).
        on_top = j.get("localization", {}).get("truth_on_top")
        if on_top is None and len(j.get("row", [])) >= 6:
            on_top = {"1": True, "0": False}.get(j["row"][-6])
        pairs = rows["original"]["correct"] + rows["original"]["incorrect"]
        n_obs = j.get("observations", int(round((1 + math.sqrt(1 + 4 * pairs)) / 2)))
        rung = {"junctions": int(j["junctions"]), "file": f,
                "mapper_per_arrival": first.get("per_arrival_mean"),
                "hypotheses": j.get("localization", {}).get("max_live_hypotheses"),
                "wall": j.get("wall_s"),
                "truth_on_top": on_top,
                "observations": n_obs,
                "time": {k: dig(t, path) for k, _, path, _ in STAGES if dig(t, path) is not None},
                "peak": {k: dig(peak, [pk]) for k, _, _, pk in STAGES
                         if pk and dig(peak, [pk]) is not None},
                "correct": rows["original"]["correct"],
                "after_radius": rows["radius"],
                "after_retrieval": rows.get("retrieval"),
                "aligned": rows.get("retrieval", rows["radius"]),
                "kept": rows["classifier"]}
        rungs.append(rung)
    rungs.sort(key=lambda r: r["junctions"])
    return rungs


def fig_scaling(ladders):
    fig, axes = plt.subplots(1, 4, figsize=(20, 4.8), layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for name, rungs, style in ladders:
        n = [r["junctions"] for r in rungs]
        for k, (key, label, _, _) in enumerate(STAGES):
            for ax, what in ((axes[0], "time"), (axes[1], "peak")):
                v = [r[what].get(key) for r in rungs]
                if not any(v):
                    continue
                e = exponent(n, v)
                tag = f"{label}{'' if name is None else ', ' + name}"
                ax.plot(n, [x if x else np.nan for x in v], style, color=colours[k],
                        marker="o", ms=3.5,
                        label=f"{tag} (n^{e:.2f})" if e is not None else tag)
        aligned = [r["aligned"]["correct"] + r["aligned"]["incorrect"] for r in rungs]
        suffix = "" if name is None else f", {name}"
        axes[2].plot(n, aligned, style, color="k", marker="o", ms=3.5,
                     label="pairs aligned in 2D" + suffix)
        ax = axes[3]
        recall = [r["kept"]["correct"] / r["correct"] if r["correct"] else np.nan for r in rungs]
        ax.plot(n, recall, style, color=colours[0], marker="o", ms=3.5, label="recall" + suffix)
        if any(r["after_retrieval"] for r in rungs):
            keeps = [r["after_retrieval"]["correct"] / r["after_radius"]["correct"]
                     if r["after_retrieval"] and r["after_radius"]["correct"] else np.nan
                     for r in rungs]
            ax.plot(n, keeps, style, color=colours[1], marker="o", ms=3.5,
                    label="correct pairs retrieval keeps" + suffix)
        fp = [r["kept"]["incorrect"] / max(1, r["correct"]) for r in rungs]
        ax.plot(n, fp, style, color=colours[3], marker="s", ms=3.5,
                label="false positives per correct pair" + suffix)
    for ax, ylabel, title in ((axes[0], "wall time [s]", "Wall time of each stage"),
                              (axes[1], "peak resident memory [MB]", "Peak memory of each stage"),
                              (axes[2], "ordered pairs", "Pairs through the 2D alignment"),
                              (axes[3], "share", "The matcher against the mine size (held out)")):
        ax.set_xscale("log")
        ax.set_yscale("linear" if ax is axes[3] else "log")
        ax.set_xlabel("junctions of the test mine")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend(fontsize=6.5)
    return fig


def ladder_md(name, rungs):
    L = [f"### {name}", ""]
    head = ["junctions", "observations"] + [f"{lab} [s]" for _, lab, _, _ in STAGES] + \
        ["peak [MB]", "aligned in 2D", "retrieval keeps (correct)", "recall", "false positives",
         "mapper [ms / arrival]", "most live hypotheses", "true map on top",
         "end to end [min]"]
    rows = []
    for r in rungs:
        ar, at, kept = r["after_radius"], r["after_retrieval"], r["kept"]
        keeps = "-" if at is None else f"{at['correct']} / {ar['correct']}"
        rows.append([r["junctions"], r["observations"]] +
                    [pl.fmt(r["time"].get(k), 3) if k in r["time"] else "-" for k, _, _, _ in STAGES] +
                    [pl.fmt(max(r["peak"].values()) if r["peak"] else None, 4),
                     r["aligned"]["correct"] + r["aligned"]["incorrect"], keeps,
                     pl.fixed(kept["correct"] / r["correct"], 3) if r["correct"] else "-",
                     kept["incorrect"],
                     "-" if r["mapper_per_arrival"] is None else pl.fmt(1e3 * r["mapper_per_arrival"], 3),
                     "-" if r["hypotheses"] is None else r["hypotheses"],
                     {True: "yes", False: "no"}.get(r["truth_on_top"], "-"),
                     "-" if r["wall"] is None else pl.fixed(r["wall"] / 60.0, 1)])
    L.append(md_table(head, rows))
    L.append("")
    n = [r["junctions"] for r in rungs]
    ex = []
    for key, label, _, _ in STAGES:
        e = exponent(n, [r["time"].get(key) for r in rungs])
        ex.append(f"{label} {'-' if e is None else f'{e:.2f}'}")
    e = exponent(n, [r["aligned"]["correct"] + r["aligned"]["incorrect"] for r in rungs])
    ex.append(f"pairs aligned {'-' if e is None else f'{e:.2f}'}")
    L.append("Fitted exponents of the wall time (time ∝ junctions^e): " + "; ".join(ex) + ".")
    L.append("")
    return L


def md_table(head, rows):
    out = ["| " + " | ".join(str(h) for h in head) + " |",
           "|" + "|".join("---:" for _ in head) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def main(argv):
    args, baseline, out = [], None, None
    it = iter(argv)
    for a in it:
        if a == "--baseline":
            baseline = next(it, None)
        elif a == "-o":
            out = next(it, None)
        else:
            args.append(a)
    if len(args) != 1 or (baseline is None and "--baseline" in argv) or (out is None and "-o" in argv):
        print(f"usage: {PROG} DIR [--baseline DIR2] [-o OUT]", file=sys.stderr)
        return 2
    ladders = [("with retrieval" if baseline else None, load_ladder(args[0]), "-")]
    if baseline:
        ladders.append(("without retrieval", load_ladder(baseline), "--"))
    out = out or args[0]
    os.makedirs(out, exist_ok=True)
    pl.setup_style()
    L = ["# Scaling: wall time and memory against the mine size", ""]
    for name, rungs, _ in ladders:
        L += ladder_md(name or "ladder", rungs)
    pl.save_png(fig_scaling(ladders), os.path.join(out, "scaling.png"))
    pl.write_text(os.path.join(out, "scaling.md"), "\n".join(L))
    return 0


if __name__ == "__main__":
    pl.run_main(PROG, main)
