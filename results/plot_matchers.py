"""The side-by-side part of a report: every graded matcher's PR and ROC curves in one figure
each, and the table of their figures (report/matchers.csv, report/matcher_curves.csv, written
by the C++ side). The wall time per pair and per query is in summary.json (timing_s.matchers),
not here: the report holds reproducible figures only. Used by plot_report.py for a
`mineloop run` directory and for a `mineloop grade` directory alike.
"""

import os

import plotlib as pl
from plotlib import InputError

import matplotlib.pyplot as plt

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf"]
STYLES = {"held_out": "-", "in_sample": ":", "scores": "-", "model": "-"}
TABLE_COLUMNS = ["matcher", "protocol", "positives", "negatives", "roc_auc", "pr_auc", "max_f1",
                 "recall_at_100_precision", "precision_at_100_recall", "recall_at_1", "queries",
                 "tp", "fp", "fn", "tn", "precision", "recall", "transform_pairs",
                 "translation_median_m", "translation_p95_m", "rotation_median_deg",
                 "rotation_p95_deg"]


def _num(v):
    return float(v) if v != "" else None


def load(d, summary_json):
    """The table and the curves, or None when the directory has no matcher table."""
    rep = os.path.join(d, "report")
    path = os.path.join(rep, "matchers.csv")
    if not os.path.isfile(path):
        return None
    t = pl.read_csv(path, TABLE_COLUMNS)
    rows = []
    for r in t.rows:
        row = {k: (r[k] if k in ("matcher", "protocol") else _num(r[k])) for k in TABLE_COLUMNS}
        rows.append(row)
    c = pl.read_csv(os.path.join(rep, "matcher_curves.csv"),
                    ["matcher", "protocol", "curve", "threshold", "x", "y"], allow_empty=True)
    curves = {}
    for r in c.rows:
        curves.setdefault((r["matcher"], r["protocol"], r["curve"]), []).append(
            (float(r["x"]), float(r["y"])))
    order = []
    for r in rows:
        if r["matcher"] not in order:
            order.append(r["matcher"])
    return {"rows": rows, "curves": curves, "order": order}


def _figure(m, curve, xlabel, ylabel, title, diagonal):
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    for k, name in enumerate(m["order"]):
        for r in m["rows"]:
            if r["matcher"] != name:
                continue
            pts = m["curves"].get((name, r["protocol"], curve), [])
            if not pts:
                continue
            area = r["pr_auc"] if curve == "pr" else r["roc_auc"]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], STYLES.get(r["protocol"], "-"),
                    color=COLOURS[k % len(COLOURS)], lw=1.6,
                    label=f"{name}, {r['protocol'].replace('_', ' ')} (area {area:.3f})")
    if diagonal:
        ax.plot([0, 1], [0, 1], color="#bbbbbb", lw=0.8, ls="--")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7, loc="lower left" if curve == "pr" else "lower right")
    return fig


def fig_pr(m):
    return _figure(m, "pr", "recall", "precision", "Precision-recall, every graded matcher", False)


def fig_roc(m):
    return _figure(m, "roc", "false-positive rate", "true-positive rate",
                   "ROC, every graded matcher", True)


def _f(v, digits=3):
    return "" if v is None else f"{v:.{digits}f}"


def markdown(m):
    """The section of report.md: the figures and the table."""
    L = ["## Every graded matcher, side by side", ""]
    L.append("![PR](figures/matchers_pr.png) ![ROC](figures/matchers_roc.png)")
    L.append("")
    r0 = m["rows"][0]
    ratio = r0["positives"] / r0["negatives"] if r0["negatives"] else 0.0
    L.append(f"Over all {int(r0['positives'] + r0['negatives'])} ordered pairs: "
             f"{int(r0['positives'])} true matches, positive:negative = 1:{1 / ratio:.1f} "
             f"(precision depends on it). R@100P: the largest recall with no false positive; "
             f"P@100R: the precision when every true match is kept (the paper's operating "
             f"point); Recall@1: the share of the {int(r0['queries'])} observations with a true "
             f"match whose top-scored other observation is one (tied top scores count only "
             f"when all of them are true matches). The operating point is what the matcher "
             f"accepted; transform errors are over its accepted true matches.")
    L.append("")
    header = ["matcher", "protocol", "ROC AUC", "PR AUC", "max F1", "R@100P", "P@100R",
              "Recall@1", "accepted (true / false)", "precision @ op.", "recall @ op.",
              "transform error median (m / deg)"]
    rows = []
    for r in m["rows"]:
        op = "" if r["tp"] is None else f"{int(r['tp'])} / {int(r['fp'])}"
        te = "" if not r["transform_pairs"] else (
            f"{r['translation_median_m']:.3f} / {r['rotation_median_deg']:.2f}")
        rows.append([r["matcher"], r["protocol"].replace("_", " "), _f(r["roc_auc"]),
                     _f(r["pr_auc"]), _f(r["max_f1"]), _f(r["recall_at_100_precision"]),
                     _f(r["precision_at_100_recall"]), _f(r["recall_at_1"]), op,
                     _f(r["precision"]), _f(r["recall"]), te])
    L.append("| " + " | ".join(header) + " |")
    L.append("|" + "|".join(["---"] * 2 + ["---:"] * (len(header) - 2)) + "|")
    for row in rows:
        L.append("| " + " | ".join(row) + " |")
    L.append("")
    return L
