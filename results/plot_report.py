#!/usr/bin/python3
"""Figures and report.md for one `mineloop run` output directory.

    /usr/bin/python3 results/plot_report.py DIR

Reads DIR/summary.json, plan.json, pairs.csv and/or pairs_in_sample.csv (those of the
protocols in report/funnel.csv), dataset/observations.json, scenario.resolved.yaml (optional:
matcher.accept_probability, default 0.1), model.json and model_in_sample.json (optional: the
thresholds learnt per degree) and the tables of DIR/report/ (funnel.csv, track.csv, nodes.csv, curves.csv,
curves.json, overlays.json and the overlay clouds it names) and, when summary.json has the
mapper's results, the localization.csv of each matcher it names. Writes DIR/figures/*.png and
DIR/report.md. Exit code 2 with a one-line message when an input is missing or malformed;
nothing is written in that case.
"""

import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep the source tree clean
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plotlib as pl  # noqa: E402
import plot_localization  # noqa: E402
import plot_matchers  # noqa: E402
from plotlib import InputError  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Polygon  # noqa: E402

PROG = "plot_report.py"
PAIR_STAGES = ["degree", "radius", "retrieval", "mse2d", "classifier", "accepted"]
REACHED = ("classifier", "accepted")
ELEMENTS = [
    # column, axis label, unit shown, scale from file unit to unit shown
    ("radius_diff_m", "Voronoi radius difference", "m", 1.0),
    ("mse2d_m2", "2D trimmed MSE", "m²", 1.0),
    ("mse3d_m2", "3D trimmed MSE", "m²", 1.0),
    ("normal_angle_rad", "median normal angle", "deg", 180.0 / math.pi),
]
ROLE_TITLES = {
    "correct_match": "Correct match",
    "hardest_false_positive": "Hardest false positive",
    "near_miss": "Near miss",
}
TARGET_COLOUR = "#1f77b4"
SOURCE_COLOUR = "#ff7f0e"


# =======================================================================================
# Loading (everything is checked before anything is drawn)

def undrivable_text(s):
    """A paragraph on the legs the vehicle could not drive (summary.json's
    survey.undrivable_legs and training_undrivable_legs); empty when there were none."""
    def one(u):
        where = f"{u['mine']}: " if "mine" in u else ""
        what = f"{where}corridor {u['corridor']} towards junction {u['to_junction']}"
        if u.get("attempted"):
            x, y = u["position"]
            what += (f" (gave up at ({x:.1f}, {y:.1f}) m after {u['recoveries']} back-offs, "
                     f"{u['outcome']})")
        else:
            what += f" ({u['outcome']}: its corridor was found undrivable before)"
        return what
    parts = []
    if s["undrivable"]:
        parts.append("the survey of this mine left out " +
                     "; ".join(one(u) for u in s["undrivable"]))
    if s["training_undrivable"]:
        parts.append("the training surveys left out " +
                     "; ".join(one(u) for u in s["training_undrivable"]))
    if not parts:
        return ""
    return ("**Legs the vehicle could not drive**: " + "; ".join(parts) +
            ". Their observations are missing (summary.json: survey.undrivable_legs, "
            "training_undrivable_legs).")


def load_summary(path):
    s = pl.read_json(path)
    if not isinstance(s, dict):
        raise InputError(path, "top level is not an object")
    out = {
        "name": pl.get(s, path, ["name"], str),
        "seed": pl.get(s, path, ["seed"], int),
        "observations": pl.get(s, path, ["observations"], int),
        "pairs": pl.get(s, path, ["pairs"], int),
        "correct_pairs": pl.get(s, path, ["correct_pairs"], int),
    }
    for k in ["degree_accuracy", "position_error_median_m", "radius_error_median_m",
              "coverage_min"]:
        out[k] = float(pl.get(s, path, ["detection", k], float))
    # Detected against true degree (absent in summaries written before it was reported).
    out["degree_confusion"] = s.get("detection", {}).get("degree_confusion", [])
    survey = s.get("survey") if isinstance(s.get("survey"), dict) else {}
    out["undrivable"] = survey.get("undrivable_legs", [])
    out["training_undrivable"] = s.get("training_undrivable_legs", [])
    out["pairs_files"] = {}
    for p in ("held_out", "in_sample"):
        block = s.get(p)
        if isinstance(block, dict) and isinstance(block.get("pairs_file"), str):
            out["pairs_files"][p] = block["pairs_file"]
    return out


def load_plan(path):
    p = pl.read_json(path)
    if not isinstance(p, dict):
        raise InputError(path, "top level is not an object")
    plan = {"boundary": pl.polygon(p, path, ["boundary", "outline"]), "pillars": [],
            "clutter": [], "falls": [], "junctions": [], "corridors": [], "dead_ends": []}
    for k, _ in enumerate(pl.get(p, path, ["pillars"], list)):
        plan["pillars"].append(pl.polygon(p, path, ["pillars", k, "outline"]))
    clutter = p.get("clutter", [])
    if not isinstance(clutter, list):
        raise InputError(path, "clutter is not a list")
    for k, c in enumerate(clutter):
        if isinstance(c, dict) and "footprint" in c:
            plan["clutter"].append(("poly", pl.polygon(p, path, ["clutter", k, "footprint"])))
        else:
            centre = pl.get(p, path, ["clutter", k, "center"], list)
            r = pl.get(p, path, ["clutter", k, "radius"], float)
            if len(centre) < 2 or not all(isinstance(v, (int, float)) for v in centre[:2]):
                raise InputError(path, f"clutter.{k}.center is not [x, y]")
            plan["clutter"].append(("circle", (float(centre[0]), float(centre[1]), float(r))))
    falls = p.get("roof_falls", [])
    if not isinstance(falls, list):
        raise InputError(path, "roof_falls is not a list")
    for k, _ in enumerate(falls):
        plan["falls"].append(pl.polygon(p, path, ["roof_falls", k, "footprint"]))
    for k, _ in enumerate(pl.get(p, path, ["truth", "junctions"], list)):
        pos = pl.get(p, path, ["truth", "junctions", k, "position"], list)
        if len(pos) < 2 or not all(isinstance(v, (int, float)) for v in pos[:2]):
            raise InputError(path, f"truth.junctions.{k}.position is not [x, y]")
        plan["junctions"].append({
            "id": pl.get(p, path, ["truth", "junctions", k, "id"], int),
            "degree": pl.get(p, path, ["truth", "junctions", k, "degree"], int),
            "x": float(pos[0]), "y": float(pos[1])})
    for k, _ in enumerate(pl.get(p, path, ["truth", "corridors"], list)):
        plan["corridors"].append(pl.polygon(p, path, ["truth", "corridors", k, "polyline"]))
    dead = p.get("truth", {}).get("dead_ends", [])
    if isinstance(dead, list):
        for k, _ in enumerate(dead):
            pos = pl.get(p, path, ["truth", "dead_ends", k, "position"], list)
            if len(pos) >= 2 and all(isinstance(v, (int, float)) for v in pos[:2]):
                plan["dead_ends"].append((float(pos[0]), float(pos[1])))
    return plan


def load_observation_degrees(path):
    """Detected degree by observation id, and the true degree (None without truth)."""
    o = pl.read_json(path)
    obs = pl.get(o, path, ["observations"], list)
    degrees, true_degrees = {}, {}
    for k, ob in enumerate(obs):
        i = pl.get(o, path, ["observations", k, "id"], int)
        if i in degrees:
            raise InputError(path, f"observation id {i} appears twice")
        degrees[i] = pl.get(o, path, ["observations", k, "degree"], int)
        if isinstance(ob, dict) and isinstance(ob.get("truth"), dict) and "degree" in ob["truth"]:
            true_degrees[i] = pl.get(o, path, ["observations", k, "truth", "degree"], int)
    if not degrees:
        raise InputError(path, "no observations")
    return degrees, (true_degrees if len(true_degrees) == len(degrees) else None)


def load_pairs(path, degrees, true_degrees):
    cols = ["i", "j", "truth", "stage", "probability"] + [e[0] for e in ELEMENTS]
    t = pl.read_csv(path, cols)
    pairs = []
    for k in range(len(t)):
        i = t.integer(k, "i")
        j = t.integer(k, "j")
        for name, v in (("i", i), ("j", j)):
            if v not in degrees:
                t.fail(k, f"{name} = {v} is not an observation id of dataset/observations.json")
        stage = t.choice(k, "stage", PAIR_STAGES)
        truth = t.integer(k, "truth")
        if truth not in (0, 1):
            t.fail(k, f"truth = {truth} is not 0 or 1")
        pair = {"i": i, "j": j, "truth": truth, "stage": stage, "degree": degrees[i]}
        if true_degrees is not None:
            pair["true_degree"] = true_degrees[i]
        if stage in REACHED:
            pair["probability"] = t.number(k, "probability")
            for col, *_ in ELEMENTS:
                pair[col] = t.number(k, col)
        pairs.append(pair)
    return pairs


def funnel_stages(groups):
    """The stages of the funnel: the paper's, with retrieval when a protocol had the stage."""
    return pl.STAGES_RETRIEVAL if any(len(g) == len(pl.STAGES_RETRIEVAL)
                                      for g in groups.values()) else pl.STAGES


def load_funnel(path):
    """Rows per (protocol, degree). When some protocol has the retrieval stage, the groups
    without it (the paper's) get one that removed nothing, so that every group has the same
    stages."""
    t = pl.read_csv(path, ["protocol", "degree", "stage", "incorrect", "correct"])
    groups, names_of = {}, {}
    for k in range(len(t)):
        proto = t.choice(k, "protocol", ["paper"] + pl.PROTOCOLS)
        deg = t.rows[k]["degree"]
        if deg != "all":
            try:
                if int(deg) < 1:
                    raise ValueError
            except ValueError:
                t.fail(k, f"degree = '{deg}' is neither 'all' nor a positive integer")
            deg = str(int(deg))
        stage = t.choice(k, "stage", pl.STAGES_RETRIEVAL)
        g = groups.setdefault((proto, deg), [])
        names = names_of.setdefault((proto, deg), [])
        order = pl.STAGES_RETRIEVAL if "retrieval" in names + [stage] else pl.STAGES
        if len(g) >= len(order) or order[len(g)] != stage:
            expected = order[len(g)] if len(g) < len(order) else "no further row"
            t.fail(k, f"{proto}/{deg}: stage '{stage}' out of order (expected {expected})")
        g.append((t.integer(k, "incorrect", 0), t.integer(k, "correct", 0)))
        names.append(stage)
    for key, g in groups.items():
        if names_of[key] not in (pl.STAGES, pl.STAGES_RETRIEVAL):
            raise InputError(path, f"{key[0]}/{key[1]} has {len(g)} of the "
                                   f"{len(pl.STAGES)} stages")
    if ("paper", "all") not in groups:
        raise InputError(path, "no rows for protocol paper, degree all")
    if not any((p, "all") in groups for p in pl.PROTOCOLS):
        raise InputError(path, "no rows for held_out or in_sample, degree all")
    for proto, deg in groups:
        if deg != "all" and (proto, "all") not in groups:
            raise InputError(path, f"rows for {proto}, degree {deg} but none for degree all")
    if funnel_stages(groups) == pl.STAGES_RETRIEVAL:
        for g in groups.values():
            if len(g) == len(pl.STAGES):
                g.insert(3, g[2])
    return groups


def load_track(path):
    t = pl.read_csv(path, ["t", "true_x", "true_y", "odom_x", "odom_y"])
    return {c: np.array(t.numbers(c)) for c in ["t", "true_x", "true_y", "odom_x", "odom_y"]}


def load_nodes(path):
    cols = ["id", "degree", "radius_m", "odom_x", "odom_y", "true_x", "true_y",
            "truth_junction", "truth_degree", "position_error_m"]
    t = pl.read_csv(path, cols)
    nodes = []
    for k in range(len(t)):
        nodes.append({
            "id": t.integer(k, "id"), "degree": t.integer(k, "degree"),
            "truth_degree": t.integer(k, "truth_degree"),
            "truth_junction": t.integer(k, "truth_junction"),
            "radius_m": t.number(k, "radius_m"),
            "odom_x": t.number(k, "odom_x"), "odom_y": t.number(k, "odom_y"),
            "true_x": t.number(k, "true_x"), "true_y": t.number(k, "true_y"),
            "position_error_m": t.number(k, "position_error_m")})
    return nodes


def load_curves(csv_path, json_path):
    t = pl.read_csv(csv_path, ["protocol", "degree", "curve", "threshold", "x", "y"])
    curves = {}
    for k in range(len(t)):
        proto = t.choice(k, "protocol", pl.PROTOCOLS)
        deg = t.rows[k]["degree"]
        if deg != "all" and not deg.isdigit():
            t.fail(k, f"degree = '{deg}' is neither 'all' nor a positive integer")
        curve = t.choice(k, "curve", ["roc", "pr"])
        x, y = t.number(k, "x"), t.number(k, "y")
        if not (-1e-9 <= x <= 1 + 1e-9 and -1e-9 <= y <= 1 + 1e-9):
            t.fail(k, f"x, y = {x}, {y} outside [0, 1]")
        c = curves.setdefault((proto, deg, curve), ([], [], []))
        c[0].append(t.number(k, "threshold", finite=False))
        c[1].append(x)
        c[2].append(y)
    if not curves:
        raise InputError(csv_path, "no curve rows")
    j = pl.read_json(json_path)
    if not isinstance(j, dict):
        raise InputError(json_path, "top level is not an object")
    stats = {}
    for (proto, deg, _curve) in curves:
        key = (proto, deg)
        if key in stats:
            continue
        stats[key] = {
            "roc_auc": float(pl.get(j, json_path, [proto, deg, "roc_auc"], float)),
            "pr_auc": float(pl.get(j, json_path, [proto, deg, "pr_auc"], float)),
            "positives": pl.get(j, json_path, [proto, deg, "positives"], int),
            "negatives": pl.get(j, json_path, [proto, deg, "negatives"], int)}
    return {k: tuple(np.array(a) for a in v) for k, v in curves.items()}, stats


def load_cloud(path, dims):
    cols = ["cloud"] + ["x", "y", "z"][:dims]
    t = pl.read_csv(path, cols)
    pts = {"target": [], "source": []}
    for k in range(len(t)):
        which = t.choice(k, "cloud", ["target", "source"])
        pts[which].append([t.number(k, c) for c in cols[1:]])
    for which in pts:
        if not pts[which]:
            raise InputError(path, f"no {which} points")
    return {w: np.array(v) for w, v in pts.items()}


def load_overlays(report_dir):
    path = os.path.join(report_dir, "overlays.json")
    j = pl.read_json(path)
    items = pl.get(j, path, ["pairs"], list)
    out = []
    seen = set()
    for k, _ in enumerate(items):
        role = pl.get(j, path, ["pairs", k, "role"], str)
        if not role or not all(c.isalnum() or c in "_-" for c in role):
            raise InputError(path, f"pairs.{k}.role '{role}' is not a plain name")
        if role in seen:
            raise InputError(path, f"role {role} appears twice")
        seen.add(role)
        o = {"role": role,
             "protocol": pl.get(j, path, ["pairs", k, "protocol"], str),
             "i": pl.get(j, path, ["pairs", k, "i"], int),
             "j": pl.get(j, path, ["pairs", k, "j"], int),
             "truth": pl.get(j, path, ["pairs", k, "truth"], int),
             "stage": pl.get(j, path, ["pairs", k, "stage"], str),
             "probability": float(pl.get(j, path, ["pairs", k, "probability"], float)),
             "xi2d": float(pl.get(j, path, ["pairs", k, "xi2d"], float)),
             "xi3d": float(pl.get(j, path, ["pairs", k, "xi3d"], float)),
             "errors": {}}
        for col, *_ in ELEMENTS:
            o["errors"][col] = float(pl.get(j, path, ["pairs", k, "errors", col], float))
        for key, dims in (("map2d", 2), ("scan3d", 3)):
            name = pl.get(j, path, ["pairs", k, key], str)
            if os.path.basename(name) != name or not name:
                raise InputError(path, f"pairs.{k}.{key} '{name}' is not a file name in report/")
            o[key] = load_cloud(os.path.join(report_dir, name), dims)
        out.append(o)
    return out


def load_accept_probability(path):
    if not os.path.isfile(path):
        return 0.1, False
    v = pl.simple_yaml_scalar(path, "matcher.accept_probability")
    if v is None:
        return 0.1, False
    try:
        p = float(v)
    except ValueError:
        raise InputError(path, f"matcher.accept_probability = '{v}' is not a number")
    if not (0.0 <= p <= 1.0):
        raise InputError(path, f"matcher.accept_probability = {p} is outside [0, 1]")
    return p, True


def load_learnt_thresholds(d):
    """Per protocol, the per-degree acceptance thresholds its model learnt by cross-validation
    (model.json's degrees.<d>.model.accept_probability; absent or null: the scenario's)."""
    out = {}
    for proto, name in (("held_out", "model.json"), ("in_sample", "model_in_sample.json")):
        path = os.path.join(d, name)
        out[proto] = {}
        if not os.path.isfile(path):
            continue
        m = pl.read_json(path)
        degrees = m.get("degrees") if isinstance(m, dict) else None
        if not isinstance(degrees, dict):
            raise InputError(path, "no \"degrees\" object")
        for key, deg in degrees.items():
            model = deg.get("model") if isinstance(deg, dict) else None
            t = model.get("accept_probability") if isinstance(model, dict) else None
            if t is None:
                continue
            if not isinstance(t, (int, float)) or not 0.0 <= t <= 1.0:
                raise InputError(path, f"degree {key}: accept_probability {t!r} not in [0, 1]")
            out[proto][int(key)] = float(t)
    return out


def load_localization(d, summary):
    """The mapper's results per matcher with the plan and the nodes its map figures are
    drawn on, or None for a run without mapper output."""
    loc = plot_localization.load(d, summary)
    if loc is None:
        return None
    nodes_path = os.path.join(d, "report", "nodes.csv")
    nodes = load_nodes(nodes_path)
    plot_localization.check_nodes(loc, nodes_path, nodes)
    return {"matchers": loc, "plan": load_plan(os.path.join(d, "plan.json")), "nodes": nodes}


def accept_threshold(data, proto, degree):
    return data["learnt_p"].get(proto, {}).get(degree, data["accept_p"])


def load_all(d):
    pl.require_dir(d)
    rep = os.path.join(d, "report")
    pl.require_dir(rep)
    data = {"dir": d}
    data["summary"] = load_summary(os.path.join(d, "summary.json"))
    data["plan"] = load_plan(os.path.join(d, "plan.json"))
    degrees, true_degrees = load_observation_degrees(
        os.path.join(d, "dataset", "observations.json"))
    data["obs_degrees"] = degrees
    data["funnel"] = load_funnel(os.path.join(rep, "funnel.csv"))
    data["protocols"] = [p for p in pl.PROTOCOLS if (p, "all") in data["funnel"]]
    data["primary"] = data["protocols"][0]
    # Each protocol names its pairs file (a run without training mines has only in_sample,
    # in pairs.csv).
    files = {"held_out": "pairs.csv", "in_sample": "pairs_in_sample.csv"}
    files.update(data["summary"]["pairs_files"])
    data["pairs"] = {p: load_pairs(os.path.join(d, files[p]), degrees, true_degrees)
                     for p in data["protocols"]}
    data["track"] = load_track(os.path.join(rep, "track.csv"))
    data["nodes"] = load_nodes(os.path.join(rep, "nodes.csv"))
    data["curves"], data["curve_stats"] = load_curves(os.path.join(rep, "curves.csv"),
                                                      os.path.join(rep, "curves.json"))
    data["overlays"] = load_overlays(rep)
    data["accept_p"], data["accept_p_from_file"] = load_accept_probability(
        os.path.join(d, "scenario.resolved.yaml"))
    data["learnt_p"] = load_learnt_thresholds(d)
    return data


# =======================================================================================
# Figures

def sorted_degrees(keys):
    return sorted({int(k) for k in keys if k != "all"})


def fig_map(data):
    plan, track, nodes, s = data["plan"], data["track"], data["nodes"], data["summary"]
    bx, by = plan["boundary"]
    xs = np.concatenate([bx, track["true_x"], track["odom_x"], [n["odom_x"] for n in nodes]])
    ys = np.concatenate([by, track["true_y"], track["odom_y"], [n["odom_y"] for n in nodes]])
    w = float(np.max(xs) - np.min(xs))
    h = float(np.max(ys) - np.min(ys))
    width = 11.0
    ax_h = min(max(width * 0.86 * h / max(w, 1e-6), 3.0), 11.0)
    degs = sorted({jn["degree"] for jn in plan["junctions"]} | {n["degree"] for n in nodes})
    entries = (8 + bool(plan["clutter"]) + bool(plan["falls"]) + bool(plan["dead_ends"])
               + 2 * len(degs))
    legend_h = 0.35 + 0.2 * math.ceil(entries / 4)
    total_h = ax_h + legend_h + 0.95
    fig = plt.figure(figsize=(width, total_h))
    ax = fig.add_axes([0.06, (legend_h + 0.55) / total_h, 0.9, ax_h / total_h])
    ax.grid(False)

    ax.add_patch(Polygon(np.column_stack([bx, by]), closed=True, facecolor="#f7f4ee",
                         edgecolor="#000000", linewidth=1.2, zorder=0))
    for px, py in plan["pillars"]:
        ax.add_patch(Polygon(np.column_stack([px, py]), closed=True, facecolor="#a6a6a6",
                             edgecolor="#555555", linewidth=0.6, zorder=1))
    for px, py in plan["falls"]:
        ax.add_patch(Polygon(np.column_stack([px, py]), closed=True, facecolor="#c49a6c",
                             edgecolor="#7a4f1e", hatch="xxx", linewidth=0.6, zorder=1))
    for kind, geo in plan["clutter"]:
        if kind == "poly":
            ax.add_patch(Polygon(np.column_stack(geo), closed=True, facecolor="#6b4f2a",
                                 edgecolor="none", zorder=2))
        else:
            ax.add_patch(plt.Circle(geo[:2], geo[2], facecolor="#6b4f2a", edgecolor="none",
                                    zorder=2))
    for cx, cy in plan["corridors"]:
        ax.plot(cx, cy, color="#7b3294", linewidth=1.4, linestyle=(0, (4, 3)), alpha=0.9,
                zorder=5)
    for x, y in plan["dead_ends"]:
        ax.plot([x], [y], marker="X", color="#7b3294", markersize=8, zorder=6)

    ax.plot(track["true_x"], track["true_y"], color="#1f3fbf", linewidth=1.1, alpha=0.8,
            zorder=4)
    ax.plot(track["odom_x"], track["odom_y"], color="#ff7f0e", linewidth=1.0, zorder=4)
    ax.plot([track["true_x"][0]], [track["true_y"][0]], marker="*", color="#1f3fbf",
            markersize=13, markeredgecolor="white", zorder=7)

    for jn in plan["junctions"]:
        ax.plot([jn["x"]], [jn["y"]], marker=pl.degree_marker(jn["degree"]),
                markersize=15, markerfacecolor="none", markeredgewidth=2.0,
                markeredgecolor=pl.degree_colour(jn["degree"]), zorder=5)
        ax.annotate(f"J{jn['id']}", (jn["x"], jn["y"]), xytext=(9, 7),
                    textcoords="offset points", fontsize=8, color="#4b1c5c", zorder=9,
                    bbox=dict(boxstyle="round,pad=0.15", facecolor="white", alpha=0.7,
                              edgecolor="none"))

    for n in nodes:
        ax.plot([n["odom_x"], n["true_x"]], [n["odom_y"], n["true_y"]], color="black",
                linewidth=0.8, zorder=6)
        ax.plot([n["true_x"]], [n["true_y"]], marker=".", color="black", markersize=4, zorder=6)
        ax.plot([n["odom_x"]], [n["odom_y"]], marker="o", markersize=6.5,
                markerfacecolor=pl.degree_colour(n["degree"]), markeredgecolor="black",
                markeredgewidth=0.6, zorder=8)
        if n["degree"] != n["truth_degree"]:
            ax.plot([n["odom_x"]], [n["odom_y"]], marker="o", markersize=13,
                    markerfacecolor="none", markeredgecolor="#d62728", markeredgewidth=1.6,
                    zorder=8)

    pad = 0.03 * max(w, h)
    ax.set_xlim(float(np.min(xs)) - pad, float(np.max(xs)) + pad)
    ax.set_ylim(float(np.min(ys)) - pad, float(np.max(ys)) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, mine frame)")
    ax.set_ylabel("y (m, mine frame)")
    wrong = sum(1 for n in nodes if n["degree"] != n["truth_degree"])
    ax.set_title(f"{s['name']} (seed {s['seed']}): plan, truth graph, tracks and "
                 f"{len(nodes)} detected nodes ({wrong} with the wrong degree)")

    handles = [
        Patch(facecolor="#a6a6a6", edgecolor="#555555", label="pillar"),
        Line2D([], [], color="black", linewidth=1.2, label="boundary rib"),
        Line2D([], [], color="#7b3294", linestyle=(0, (4, 3)), label="truth corridor (GVD)"),
        Line2D([], [], color="#1f3fbf", linewidth=1.3, label="true track"),
        Line2D([], [], color="#ff7f0e", linewidth=1.0,
               label="odometry track (anchored at true start)"),
        Line2D([], [], marker="*", color="#1f3fbf", linestyle="none", markersize=11,
               label="start"),
    ]
    if plan["clutter"]:
        handles.append(Patch(facecolor="#6b4f2a", label="clutter"))
    if plan["falls"]:
        handles.append(Patch(facecolor="#c49a6c", edgecolor="#7a4f1e", hatch="xxx",
                             label="roof fall"))
    if plan["dead_ends"]:
        handles.append(Line2D([], [], marker="X", color="#7b3294", linestyle="none",
                              label="dead end"))
    for d in degs:
        handles.append(Line2D([], [], marker=pl.degree_marker(d), markersize=10,
                              markerfacecolor="none", markeredgewidth=2.0,
                              markeredgecolor=pl.degree_colour(d), linestyle="none",
                              label=f"truth junction, degree {d}"))
    for d in degs:
        handles.append(Line2D([], [], marker="o", markersize=7,
                              markerfacecolor=pl.degree_colour(d), markeredgecolor="black",
                              linestyle="none", label=f"detected node, degree {d} (odometry)"))
    handles.append(Line2D([], [], color="black", linewidth=0.8, marker=".", markersize=4,
                          label="line to true-pose placement"))
    handles.append(Line2D([], [], marker="o", markersize=11, markerfacecolor="none",
                          markeredgecolor="#d62728", markeredgewidth=1.6, linestyle="none",
                          label="detected degree wrong"))
    fig.legend(handles=handles, loc="lower center", ncol=4, frameon=False,
               bbox_to_anchor=(0.5, 0.005))
    return fig


def _bar_labels(ax, bars, values):
    for b, v in zip(bars, values):
        ax.annotate(str(v), (b.get_x() + b.get_width() / 2, max(v, 0)), xytext=(0, 2),
                    textcoords="offset points", ha="center", va="bottom", fontsize=6.5)


def fig_funnel(data):
    funnel = data["funnel"]
    series = ["paper"] + data["protocols"]
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), layout="constrained")
    stages = funnel_stages(funnel)
    x = np.arange(len(stages))
    width = 0.27
    top = 1
    for panel, (ax, col, label) in enumerate(zip(axes, [0, 1], ["incorrect", "correct"])):
        for k, proto in enumerate(series):
            vals = [v[col] for v in funnel[(proto, "all")]]
            top = max(top, max(vals))
            bars = ax.bar(x + (k - (len(series) - 1) / 2) * width, vals, width, color=pl.PROTOCOL_COLOURS[proto],
                          label=pl.PROTOCOL_LABELS[proto], zorder=3)
            _bar_labels(ax, bars, vals)
        pl.count_axis(ax)
        ax.set_xticks(x)
        ax.set_xticklabels([pl.STAGE_LABELS[s] for s in stages], rotation=15)
        ax.set_xlabel("stage of comparison (pairs remaining after it)")
        ax.set_ylabel(f"{label} pairs remaining (count, log scale)")
        ax.set_title(f"{label.capitalize()} pairs remaining")
    for ax in axes:
        ax.set_ylim(0, top * 3.0)
        ax.grid(axis="x", visible=False)
    axes[0].legend(loc="upper right")
    ours = " and ".join(pl.PROTOCOL_LABELS[p] for p in data["protocols"])
    fig.suptitle(f"Matching funnel (Table 1): ours ({ours}) beside the paper's", fontsize=11)
    return fig


def _bins(values):
    v = np.asarray(values, dtype=float)
    pos = v[v > 0]
    lo, hi = float(np.min(v)), float(np.max(v))
    if len(pos) and float(np.max(pos)) / float(np.min(pos)) > 20.0:
        edges = np.logspace(math.log10(np.min(pos)), math.log10(np.max(pos)), 26)
        return edges, True, float(np.min(pos))
    if hi - lo < 1e-12:
        span = max(abs(hi) * 0.1, 1e-6)
        lo, hi = lo - span, hi + span
    return np.linspace(lo, hi, 26), False, None


def fig_errors(data, degree):
    proto = data["primary"]
    pairs = [p for p in data["pairs"][proto]
             if p["stage"] in REACHED and p["degree"] == degree]
    match = [p for p in pairs if p["truth"] == 1]
    non = [p for p in pairs if p["truth"] == 0]
    fig, axes = plt.subplots(2, 4, figsize=(14, 6.4), sharex="col", layout="constrained")
    stats = {}
    for c, (col, label, unit, scale) in enumerate(ELEMENTS):
        allv = [p[col] * scale for p in pairs]
        stats[col] = {}
        if not allv:
            for r in range(2):
                axes[r, c].text(0.5, 0.5, "no pairs", ha="center", va="center",
                                transform=axes[r, c].transAxes)
            axes[1, c].set_xlabel(f"{label} ({unit})")
            continue
        edges, logx, floor = _bins(allv)
        for r, (group, name, colour) in enumerate([(match, "matches", pl.MATCH_COLOUR),
                                                   (non, "non-matches", pl.NONMATCH_COLOUR)]):
            ax = axes[r, c]
            vals = np.array([p[col] * scale for p in group], dtype=float)
            if logx:
                pl.log_axis(ax.xaxis, edges[0], edges[-1])
                vals = np.maximum(vals, floor)
            if len(vals):
                ax.hist(vals, bins=edges, weights=np.full(len(vals), 1.0 / len(vals)),
                        color=colour, edgecolor="white", linewidth=0.4, zorder=3)
                med = float(np.median(vals))
                ax.axvline(med, color="black", linestyle="--", linewidth=1.0, zorder=4)
                ax.text(0.97, 0.95, f"n = {len(vals)}\nmedian {pl.fmt(med)} {unit}",
                        transform=ax.transAxes, ha="right", va="top", fontsize=7.5,
                        bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"))
                stats[col][name] = med / scale
                ax.set_ylim(0, ax.get_ylim()[1] * 1.3)
            else:
                ax.text(0.5, 0.5, f"no {name}", ha="center", va="center",
                        transform=ax.transAxes)
            if c == 0:
                ax.set_ylabel(f"{name}\nfraction of pairs")
            if r == 0:
                ax.set_title(label)
        axes[1, c].set_xlabel(f"{label} ({unit}{', log scale' if logx else ''})")
    fig.suptitle(f"Error-vector elements, degree {degree}, {pl.PROTOCOL_LABELS[proto]} (Fig. 5): "
                 f"{len(match)} matches (top) and {len(non)} non-matches (bottom) "
                 f"that reached the classifier", fontsize=11)
    return fig, {"matches": len(match), "non_matches": len(non), "medians": stats,
                 "protocol": proto}


def fig_classifier(data, degrees):
    tp = data["accept_p"]
    rows = len(degrees)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 3.1 * rows + 0.8), squeeze=False,
                             layout="constrained")
    edges = np.linspace(0.0, 1.0, 21)
    counts = {}
    for r, d in enumerate(degrees):
        for c, (truth, name) in enumerate([(1, "matches"), (0, "non-matches")]):
            ax = axes[r, c]
            ymax = 1
            for proto in data["protocols"]:
                style = "bar" if proto == data["primary"] else "step"
                group = [p for p in data["pairs"][proto]
                         if p["stage"] in REACHED and p["degree"] == d and p["truth"] == truth]
                acc = sum(1 for p in group if p["stage"] == "accepted")
                counts[(proto, d, truth)] = (acc, len(group))
                vals = [p["probability"] for p in group]
                label = f"{pl.PROTOCOL_LABELS[proto]}: {acc} of {len(group)} accepted"
                if style == "bar":
                    h, _, _ = ax.hist(vals, bins=edges, color=pl.PROTOCOL_COLOURS[proto],
                                      alpha=0.85, label=label, zorder=3)
                else:
                    h, _, _ = ax.hist(vals, bins=edges, histtype="step", linewidth=1.6,
                                      linestyle="--", color=pl.PROTOCOL_COLOURS[proto],
                                      label=label, zorder=4)
                ymax = max(ymax, float(np.max(h)) if len(vals) else 0)
            ths = {proto: accept_threshold(data, proto, d) for proto in data["protocols"]}
            if len(set(ths.values())) <= 1:
                t = next(iter(ths.values()), tp)
                ax.axvline(t, color="#d62728", linestyle="-", linewidth=1.4, zorder=5,
                           label=f"accept threshold P = {pl.fmt(t)}")
            else:  # learnt per degree and protocol (matcher.cv_missed_cost)
                for proto, t in ths.items():
                    ax.axvline(t, color="#d62728", linewidth=1.4, zorder=5,
                               linestyle="-" if proto == data["primary"] else "--",
                               label=f"{pl.PROTOCOL_LABELS[proto]} threshold P = {pl.fmt(t)}")
            pl.count_axis(ax)
            ax.set_ylim(0, ymax * 25.0)
            ax.set_xlim(0, 1)
            ax.set_title(f"degree {d}: {name}")
            ax.set_ylabel("pairs (count, log scale)")
            ax.legend(loc="upper center", fontsize=7.5, ncol=2)
        axes[r, 0].set_xlabel("classifier output P(match)")
        axes[r, 1].set_xlabel("classifier output P(match)")
    fig.suptitle("Classifier output over matches (left) and non-matches (right) that reached "
                 "the classifier (Fig. 6)", fontsize=11)
    return fig, counts


def _operating_point(curve, tp):
    thr, x, y = curve
    ok = np.where(thr >= tp)[0]
    if not len(ok):
        return None
    k = ok[np.argmin(thr[ok])]
    return float(x[k]), float(y[k])


def _accepted_point(pairs, curve):
    """The accepted pairs' (false-positive rate, recall) or (recall, precision)."""
    pos = sum(1 for p in pairs if p["truth"] == 1)
    neg = len(pairs) - pos
    tp_n = sum(1 for p in pairs if p["stage"] == "accepted" and p["truth"] == 1)
    fp_n = sum(1 for p in pairs if p["stage"] == "accepted" and p["truth"] == 0)
    if curve == "roc":
        return (fp_n / neg if neg else 0.0), (tp_n / pos if pos else 0.0)
    if tp_n + fp_n == 0:
        return None
    return (tp_n / pos if pos else 0.0), tp_n / (tp_n + fp_n)


def fig_roc_pr(data):
    curves, stats, tp = data["curves"], data["curve_stats"], data["accept_p"]
    learnt = any(data["learnt_p"].values())
    degs = sorted_degrees(d for (_, d, _) in curves)
    styles = {"all": "-"}
    dash = [(0, (5, 2)), (0, (2, 1.5)), (0, (6, 2, 1, 2)), (0, (1, 1))]
    for k, d in enumerate(degs):
        styles[str(d)] = dash[k % len(dash)]
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.2), layout="constrained")
    inset = axes[0].inset_axes([0.33, 0.3, 0.6, 0.5])
    inset_max = 0.1
    for ax, curve, auc_key in [(axes[0], "roc", "roc_auc"), (axes[1], "pr", "pr_auc")]:
        for proto in pl.PROTOCOLS:
            for d in ["all"] + [str(d) for d in degs]:
                key = (proto, d, curve)
                if key not in curves:
                    continue
                st = stats[(proto, d)]
                _, x, y = curves[key]
                dlabel = "all degrees" if d == "all" else f"degree {d}"
                label = (f"{pl.PROTOCOL_LABELS[proto]}, {dlabel}: AUC {st[auc_key]:.3f} "
                         f"({st['positives']} matches / {st['negatives']} non-matches)")
                targets = [ax, inset] if curve == "roc" else [ax]
                for a in targets:
                    a.plot(x, y, color=pl.PROTOCOL_COLOURS[proto], linestyle=styles[d],
                           linewidth=2.0 if d == "all" else 1.2, label=label,
                           zorder=4 if d == "all" else 3)
                op = None
                if d == "all":
                    op = (_operating_point(curves[key], tp) if not learnt
                          else _accepted_point(data["pairs"][proto], curve))
                if op is not None:
                    if curve == "roc":
                        inset_max = max(inset_max, op[0] * 1.5)
                    for a in targets:
                        a.plot([op[0]], [op[1]], marker="o", markersize=8,
                               color=pl.PROTOCOL_COLOURS[proto], markeredgecolor="black",
                               zorder=6)
        ax.set_xlim(-0.01, 1.01)
        ax.set_ylim(-0.01, 1.03)
        ax.set_aspect("equal")
    axes[0].plot([0, 1], [0, 1], color="#999999", linewidth=0.8, linestyle=":", zorder=1)
    inset_max = min(inset_max, 1.0)
    inset.set_xlim(0, inset_max)
    inset.set_ylim(0, 1.02)
    inset.set_title(f"false-positive rate 0 to {inset_max:.2g}", fontsize=7.5)
    inset.tick_params(labelsize=7)
    axes[0].indicate_inset_zoom(inset, edgecolor="#555555")
    axes[0].set_xlabel("false-positive rate (incorrect pairs accepted / all incorrect)")
    axes[0].set_ylabel("true-positive rate (correct pairs accepted / all correct)")
    axes[0].set_title("ROC over all ordered pairs")
    axes[1].set_xlabel("recall (correct pairs accepted / all correct)")
    axes[1].set_ylabel("precision (correct / all accepted)")
    axes[1].set_title("Precision-recall over all ordered pairs")
    marker = Line2D([], [], marker="o", markersize=8, color="white", markeredgecolor="black",
                    linestyle="none",
                    label="operating point (thresholds learnt per degree)" if learnt
                    else f"operating point, P ≥ {pl.fmt(tp)}")
    for ax, loc in [(axes[0], "lower right"), (axes[1], "lower left")]:
        h, _ = ax.get_legend_handles_labels()
        ax.legend(handles=h + [marker], loc=loc, fontsize=7)
    fig.suptitle("Classifier ROC and precision-recall (solid: all degrees; dashed: per degree)",
                 fontsize=11)
    return fig


def _truth_word(t):
    return "match" if t == 1 else "not a match"


def overlay_title(o):
    e = o["errors"]
    role = ROLE_TITLES.get(o["role"], o["role"].replace("_", " ").capitalize())
    return (f"{role}: source i = {o['i']} onto target j = {o['j']} "
            f"(truth: {_truth_word(o['truth'])}), {pl.PROTOCOL_LABELS.get(o['protocol'], o['protocol'])}, "
            f"stage {o['stage']}, P = {o['probability']:.3f}\n"
            f"|Δr| = {pl.fmt(e['radius_diff_m'])} m, 2D MSE = {pl.fmt(e['mse2d_m2'])} m² "
            f"(ξ2D = {o['xi2d']:.2f}), 3D MSE = {pl.fmt(e['mse3d_m2'])} m² "
            f"(ξ3D = {o['xi3d']:.2f}), normal angle = "
            f"{math.degrees(e['normal_angle_rad']):.2f} deg")


def fig_overlay(o):
    fig, axes = plt.subplots(1, 2, figsize=(13, 7.0), layout="constrained")
    for ax, key, what, size in [(axes[0], "map2d", "2D local maps", 0.6),
                                (axes[1], "scan3d", "3D scans, top-down (x-y)", 0.35)]:
        cl = o[key]
        ax.scatter(cl["target"][:, 0], cl["target"][:, 1], s=size, color=TARGET_COLOUR,
                   linewidths=0, alpha=0.6, rasterized=False, zorder=3)
        ax.scatter(cl["source"][:, 0], cl["source"][:, 1], s=size, color=SOURCE_COLOUR,
                   linewidths=0, alpha=0.6, zorder=4)
        ax.plot([0], [0], marker="+", markersize=14, markeredgewidth=2, color="black", zorder=5)
        ax.set_aspect("equal")
        ax.set_xlabel(f"x (m, node frame of target j = {o['j']})")
        ax.set_ylabel("y (m)")
        ax.set_title(f"{what}: {len(cl['target'])} target, {len(cl['source'])} source points")
        handles = [
            Line2D([], [], marker="o", color=TARGET_COLOUR, linestyle="none",
                   label=f"target j = {o['j']}"),
            Line2D([], [], marker="o", color=SOURCE_COLOUR, linestyle="none",
                   label=f"source i = {o['i']}, moved by the final transform"),
            Line2D([], [], marker="+", color="black", linestyle="none", markersize=10,
                   markeredgewidth=2, label="target's Voronoi node"),
        ]
        ax.legend(handles=handles, loc="upper right", fontsize=7.5, framealpha=0.9)
    fig.suptitle(overlay_title(o), fontsize=10)
    return fig


# =======================================================================================
# report.md

def md_table(header, rows, align=None):
    align = align or ["---"] + ["---:"] * (len(header) - 1)
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out)


def track_numbers(track, nodes):
    tx, ty, ox, oy = track["true_x"], track["true_y"], track["odom_x"], track["odom_y"]
    length = float(np.sum(np.hypot(np.diff(tx), np.diff(ty))))
    drift = np.hypot(ox - tx, oy - ty)
    offs = np.array([math.hypot(n["odom_x"] - n["true_x"], n["odom_y"] - n["true_y"])
                     for n in nodes])
    return {"length": length, "duration": float(track["t"][-1] - track["t"][0]),
            "end_drift": float(drift[-1]), "max_drift": float(np.max(drift)),
            "node_offset_median": float(np.median(offs)), "node_offset_max": float(np.max(offs))}


def sentence(text):
    return (text[:1].upper() + text[1:] + ".") if text else ""


def degree_basis(pairs, counts):
    """Which degree of the source observation splits `counts` ({degree: (incorrect,
    correct)} over all pairs): "detected", "true", "both" (they agree) or None."""
    found = []
    for basis, key in (("detected", "degree"), ("true", "true_degree")):
        got = {}
        for p in pairs:
            if key not in p:
                break
            g = got.setdefault(str(p[key]), [0, 0])
            g[p["truth"]] += 1
        else:
            if {d: tuple(v) for d, v in got.items()} == {d: tuple(v) for d, v in counts.items()}:
                found.append(basis)
    if len(found) == 2:
        return "both"
    return found[0] if found else None


BASIS_TEXT = {
    "both": "the degree of the source observation i (detected and true degree agree on every "
            "pair here)",
    "detected": "the detected degree of the source observation i",
    "true": "the true degree of the junction that source observation i saw",
    None: "the degree given in report/funnel.csv",
}


def localization_markdown(loc):
    """The section of report.md on the mapper: the table, then the figures."""
    L = ["## Global localization (the mapper)", ""]
    L += plot_localization.markdown(loc["matchers"])
    L += ["![localization](figures/localization.png)", "",
          "Per matcher (one line each), after each arrival: the number of maps the mapper "
          "holds (top, log scale) and the rank of the true map among them (bottom; an x "
          "where it is not held).", ""]
    for m in loc["matchers"]:
        L += [f"![map, {m['name']}](figures/localization_map_{m['name']}.png)", ""]
    L += ["Each map is the best final map of one matcher, drawn where the data set's truth "
          "puts each arrival (the mapper never sees it): green dots are arrivals of a place "
          "that is exactly one junction, red lines join the junctions of a place that merges "
          "several, orange rings mark a junction split into several places.", ""]
    return L


def save_localization(loc, save):
    save(plot_localization.fig_hypotheses(loc["matchers"]), "localization.png")
    for m in loc["matchers"]:
        save(plot_localization.fig_map(loc["plan"], loc["nodes"], m["rows"], m["name"],
                                       m["summary"]), f"localization_map_{m['name']}.png")


def write_report(data, figs):
    s, funnel = data["summary"], data["funnel"]
    protos = data["protocols"]
    paper = funnel[("paper", "all")]
    nodes = data["nodes"]
    tp = data["accept_p"]
    learnt = {proto: th for proto, th in data["learnt_p"].items() if th}
    accept_text = f"accept P ≥ {pl.fmt(tp)}"
    if learnt:
        accept_text += "; " + "; ".join(
            f"{proto.replace('_', '-')}: learnt per degree by cross-validation, " + ", ".join(
                f"degree {d} P ≥ {pl.fmt(t)}" for d, t in sorted(th.items()))
            for proto, th in learnt.items())
    deg_right = sum(1 for n in nodes if n["degree"] == n["truth_degree"])
    about = {"held_out": "classifier and thresholds trained on other generated mines",
             "in_sample": "trained on this mine, as the paper did"}
    L = []
    L.append(f"# mineloop report: {s['name']} (seed {s['seed']})")
    L.append("")
    kept = []
    for proto in protos:
        f = funnel[(proto, "all")]
        kept.append(f"the {proto.replace('_', '-')} protocol ({about[proto]}) keeps "
                    f"{f[-1][0]} incorrect and {f[-1][1]} of {f[0][1]} correct pairs")
    L.append(
        f"The survey made {s['observations']} node observations (a stop at a corridor "
        f"intersection, reached along one corridor), giving {s['pairs']} ordered pairs of which "
        f"{s['correct_pairs']} are correct (both observations of the same junction). The detected "
        f"degree was right for {pl.percent(s['degree_accuracy'], 1.0)} of the observations; the "
        f"median node position error was {s['position_error_median_m']:.3f} m and the median "
        f"Voronoi radius error {s['radius_error_median_m']:.3f} m. After the classifier "
        f"({accept_text}), " + "; ".join(kept) + ". The paper kept "
        f"{paper[-1][0]} incorrect and {paper[-1][1]} of {paper[0][1]} correct pairs "
        f"(Bruceton mine, {paper[0][0] + paper[0][1]} ordered pairs).")
    L.append("")
    undrivable = undrivable_text(s)
    if undrivable:
        L.append(undrivable)
        L.append("")
    if s["degree_confusion"]:
        L.append("## Detected against true degree (observations)")
        L.append("")
        seen = sorted({r["detected_degree"] for r in s["degree_confusion"]})
        true = sorted({r["true_degree"] for r in s["degree_confusion"]})
        count = {(r["true_degree"], r["detected_degree"]): r["observations"]
                 for r in s["degree_confusion"]}
        L.append(md_table(["true \\ detected"] + [str(d) for d in seen],
                          [[str(t)] + [count.get((t, d), 0) for d in seen] for t in true]))
        L.append("")
    L.append("## Pairs remaining after each stage (Table 1)")
    L.append("")
    rows = []
    for k, st in enumerate(funnel_stages(funnel)):
        # The paper had no retrieval stage.
        row = [pl.STAGE_LABELS[st]] + (["-", "-"] if st == "retrieval" else [paper[k][0], paper[k][1]])
        for proto in protos:
            row += [funnel[(proto, "all")][k][0], funnel[(proto, "all")][k][1]]
        rows.append(row)
    header = ["stage", "paper: incorrect", "paper: correct"]
    for proto in protos:
        header += [f"{pl.PROTOCOL_LABELS[proto]}: incorrect", f"{pl.PROTOCOL_LABELS[proto]}: correct"]
    L.append(md_table(header, rows))
    L.append("")
    per_degree = [p for p in protos if sorted_degrees(d for (q, d) in funnel if q == p)]
    if per_degree:
        L.append("## Per degree (incorrect / correct)")
        L.append("")
    for proto in per_degree:
        degs = sorted_degrees(d for (q, d) in funnel if q == proto)
        basis = degree_basis(data["pairs"][proto],
                             {str(d): funnel[(proto, str(d))][0] for d in degs})
        L.append(f"{pl.PROTOCOL_LABELS[proto].capitalize()}, split by {BASIS_TEXT[basis]}:")
        L.append("")
        rows = []
        for k, st in enumerate(funnel_stages(funnel)):
            rows.append([pl.STAGE_LABELS[st]] +
                        [f"{funnel[(proto, str(d))][k][0]} / {funnel[(proto, str(d))][k][1]}"
                         for d in degs])
        L.append(md_table(["stage"] + [f"degree {d}" for d in degs], rows))
        L.append("")

    L.append("## Figures")
    L.append("")
    # Map
    tn = track_numbers(data["track"], nodes)
    L.append("### Map")
    L.append("")
    L.append("![map](figures/map.png)")
    L.append("")
    L.append(
        f"Pillars (grey), the truth graph (dashed corridors, junctions marked by degree), the "
        f"true track ({tn['length']:.1f} m in {tn['duration']:.0f} s) and the odometry track "
        f"started at the true start pose, which drifts to {tn['end_drift']:.2f} m from the "
        f"true track at the end (at most {tn['max_drift']:.2f} m). Each of the {len(nodes)} "
        f"detected nodes is drawn where odometry places it, coloured by its detected degree "
        f"({deg_right} of {len(nodes)} right; a red ring marks a wrong one), with a line to "
        f"where the true pose places it (median {tn['node_offset_median']:.2f} m, at most "
        f"{tn['node_offset_max']:.2f} m apart).")
    L.append("")
    # Funnel
    L.append("### Funnel")
    L.append("")
    L.append("![funnel](figures/funnel.png)")
    L.append("")
    parts = []
    for proto in protos:
        f = funnel[(proto, "all")]
        parts.append(f"{pl.PROTOCOL_LABELS[proto]}: incorrect {f[0][0]} → {f[-1][0]}, correct "
                     f"{f[0][1]} → {f[-1][1]}")
    parts.append(f"paper: incorrect {paper[0][0]} → {paper[-1][0]}, correct {paper[0][1]} → "
                 f"{paper[-1][1]}")
    L.append("Incorrect (left) and correct (right) pairs remaining after each stage, on a log "
             "scale. " + sentence("; ".join(parts)))
    L.append("")
    # Errors
    L.append("### Error-vector distributions (Fig. 5)")
    L.append("")
    for d, st in figs["errors"]:
        L.append(f"![errors, degree {d}](figures/errors_deg{d}.png)")
        L.append("")
        meds = st["medians"]
        parts = []
        for col, label, unit, scale in ELEMENTS:
            m = meds.get(col, {})
            a, b = m.get("matches"), m.get("non-matches")
            if a is None and b is None:
                continue
            parts.append(f"{label} {pl.fmt(a * scale) if a is not None else 'n/a'} vs "
                         f"{pl.fmt(b * scale) if b is not None else 'n/a'} {unit}")
        L.append(
            f"Degree {d} (the detected degree of the source observation i, which picks the "
            f"classifier), {pl.PROTOCOL_LABELS[st['protocol']]}: the four error elements of the "
            f"{st['matches']} matches (top) and {st['non_matches']} non-matches (bottom) that "
            f"passed the degree, radius and 2D MSE tests, each histogram normalised to its own "
            f"count. Medians, matches vs non-matches: " +
            ("; ".join(parts) if parts else "none") + ".")
        L.append("")
    # Classifier
    L.append("### Classifier output (Fig. 6)")
    L.append("")
    L.append("![classifier](figures/classifier.png)")
    L.append("")
    counts = figs["classifier"]
    parts = []
    for d in figs["degrees"]:
        for proto in protos:
            am, nm = counts[(proto, d, 1)]
            an, nn = counts[(proto, d, 0)]
            parts.append(f"degree {d} {pl.PROTOCOL_LABELS[proto]}: {am} of {nm} matches and "
                         f"{an} of {nn} non-matches accepted")
    src = "from scenario.resolved.yaml" if data["accept_p_from_file"] else "the default"
    styles = f"bars are {pl.PROTOCOL_LABELS[protos[0]]}"
    if len(protos) > 1:
        styles += f", the dashed outline is {pl.PROTOCOL_LABELS[protos[1]]}"
    L.append(
        f"Histograms of P(match) for the pairs that reached the classifier, per detected "
        f"degree; {styles}, and the red line is the accept threshold P = {pl.fmt(tp)} ({src}). "
        + sentence("; ".join(parts)))
    L.append("")
    # ROC / PR
    L.append("### ROC and precision-recall")
    L.append("")
    L.append("![roc_pr](figures/roc_pr.png)")
    L.append("")
    cs = data["curve_stats"]
    parts = []
    for proto in pl.PROTOCOLS:
        if (proto, "all") in cs:
            c = cs[(proto, "all")]
            parts.append(f"{pl.PROTOCOL_LABELS[proto]} ROC AUC {c['roc_auc']:.3f}, PR AUC "
                         f"{c['pr_auc']:.3f} ({c['positives']} matches, {c['negatives']} "
                         f"non-matches)")
    basis_note = ""
    for proto in pl.PROTOCOLS:
        degs = sorted({d for (p, d) in cs if p == proto and d != "all"})
        if degs and proto in data["pairs"]:
            basis = degree_basis(data["pairs"][proto],
                                 {d: (cs[(proto, d)]["negatives"], cs[(proto, d)]["positives"])
                                  for d in degs})
            basis_note = f" The per-degree curves split the pairs by {BASIS_TEXT[basis]}."
            break
    L.append(
        f"ROC (left) and precision-recall (right) of the whole matcher as the accept threshold "
        f"varies, over all ordered pairs (a pair an earlier stage rejected counts as never "
        f"accepted); solid lines are all degrees, dashed lines one degree each, and the dot is "
        + ("the operating point, the pairs accepted at the thresholds learnt per degree. "
           if learnt else f"the operating point at P ≥ {pl.fmt(tp)}. ")
        + "All degrees: " + "; ".join(parts) + "."
        + basis_note)
    L.append("")
    # Overlays
    L.append("### Alignment examples")
    L.append("")
    roles = {o["role"] for o in data["overlays"]}
    for o in data["overlays"]:
        e = o["errors"]
        title = ROLE_TITLES.get(o["role"], o["role"].replace("_", " ").capitalize())
        L.append(f"![{o['role']}](figures/overlay_{o['role']}.png)")
        L.append("")
        L.append(
            f"{title}: source observation i = {o['i']} aligned onto target j = {o['j']} "
            f"(truth: {_truth_word(o['truth'])}; "
            f"{pl.PROTOCOL_LABELS.get(o['protocol'], o['protocol'])}, stage {o['stage']}, "
            f"P = {o['probability']:.3f}). Left the 2D local maps, right the 3D scans seen from "
            f"above, both in j's node frame with i moved by the final transform. Errors: radius "
            f"difference {pl.fmt(e['radius_diff_m'])} m, 2D MSE {pl.fmt(e['mse2d_m2'])} m² "
            f"(ξ2D {o['xi2d']:.2f}), 3D MSE {pl.fmt(e['mse3d_m2'])} m² (ξ3D {o['xi3d']:.2f}), "
            f"median normal angle {math.degrees(e['normal_angle_rad']):.2f} deg.")
        L.append("")
    for role in ROLE_TITLES:
        if role not in roles:
            L.append(f"No {ROLE_TITLES[role].lower()} figure: the run has no such pair.")
            L.append("")
    if data.get("matchers") is not None:
        L += plot_matchers.markdown(data["matchers"])
    if data.get("localization") is not None:
        L += localization_markdown(data["localization"])
    pl.write_text(os.path.join(data["dir"], "report.md"), "\n".join(L).rstrip() + "\n")


# =======================================================================================

def report_side_by_side(d, summary, matchers, save):
    """report.md of a directory whose first matcher is not the paper's: every matcher's
    curves and, when the run has them, the mapper's results."""
    if matchers is None:
        raise InputError(os.path.join(d, "report", "matchers.csv"), "missing")
    loc = load_localization(d, summary)
    save(plot_matchers.fig_pr(matchers), "matchers_pr.png")
    save(plot_matchers.fig_roc(matchers), "matchers_roc.png")
    title = summary.get("name") or summary.get("scores") or d
    L = [f"# mineloop report: {title}", ""] + plot_matchers.markdown(matchers)
    if loc is not None:
        save_localization(loc, save)
        L += localization_markdown(loc)
    pl.write_text(os.path.join(d, "report.md"), "\n".join(L).rstrip() + "\n")


def main(argv):
    if len(argv) != 1:
        print(f"usage: {PROG} DIR  (DIR: the output directory of mineloop run, with report/)",
              file=sys.stderr)
        return 2
    pl.setup_style()
    summary = pl.read_json(os.path.join(argv[0], "summary.json"))
    matchers = plot_matchers.load(argv[0], summary if isinstance(summary, dict) else {})
    figdir = os.path.join(argv[0], "figures")
    written = set()

    def save(fig, name):
        os.makedirs(figdir, exist_ok=True)
        pl.save_png(fig, os.path.join(figdir, name))
        written.add(name)

    if isinstance(summary, dict) and (summary.get("format") == "mineloop.grade/1"
                                      or summary.get("matcher", "paper") != "paper"):
        # Scores graded from outside, or a run led by another matcher: the side-by-side part.
        report_side_by_side(argv[0], summary, matchers, save)
        return 0
    data = load_all(argv[0])
    data["matchers"] = matchers
    data["localization"] = load_localization(argv[0], summary)

    save(fig_map(data), "map.png")
    save(fig_funnel(data), "funnel.png")
    degrees = sorted(set(data["obs_degrees"].values()))
    figs = {"errors": [], "degrees": degrees}
    for d in degrees:
        fig, st = fig_errors(data, d)
        save(fig, f"errors_deg{d}.png")
        figs["errors"].append((d, st))
    fig, figs["classifier"] = fig_classifier(data, degrees)
    save(fig, "classifier.png")
    save(fig_roc_pr(data), "roc_pr.png")
    for o in data["overlays"]:
        save(fig_overlay(o), f"overlay_{o['role']}.png")
    if matchers is not None:
        save(plot_matchers.fig_pr(matchers), "matchers_pr.png")
        save(plot_matchers.fig_roc(matchers), "matchers_roc.png")
    if data["localization"] is not None:
        save_localization(data["localization"], save)
    # Figures of an earlier run that this run does not produce would be misleading.
    for name in sorted(os.listdir(figdir)):
        if name in written or not name.endswith(".png"):
            continue
        if name.startswith(("errors_deg", "overlay_", "localization")):
            os.remove(os.path.join(figdir, name))
    write_report(data, figs)
    return 0


if __name__ == "__main__":
    pl.run_main(PROG, main)
