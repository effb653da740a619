#!/usr/bin/python3
"""Load a `mineloop export` file (format mineloop.export/1, docs/export.md) with h5py and numpy.

    /usr/bin/python3 results/load_export.py FILE.h5     # prints a summary

As a module:

    from load_export import load, cloud
    x = load("x.h5")
    ds = x["datasets"][0]
    pts = cloud(ds, "scan3d", 5)                      # [n, 3] points of observation 5
    correct = ds["pairs"]["truth"] == 1
    T = ds["pairs"]["T_target_source_truth"][correct]  # [c, 4, 4], node i -> node j
"""
import json
import sys

import h5py
import numpy as np

FORMAT = "mineloop.export/1"


def _group(g):
    """Every dataset of an HDF5 group as a numpy array, by name."""
    return {name: g[name][()] for name in g}


def load(path):
    """The whole file as plain Python and numpy: a dict with the root attributes (`format`,
    `model_protocol`, `model_file`, `model` parsed from its JSON) and `datasets`, one dict per
    data set with `source`, `provenance` (parsed) and one dict of numpy arrays per group
    (`observations`, `map2d`, `scan3d`, `truth`, `pairs`), plus the name lists
    `stage_names`, `status_names` and `error_columns`."""
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not a {FORMAT} file (format {f.attrs.get('format')!r})")
        out = {
            "format": f.attrs["format"],
            "model_protocol": f.attrs["model_protocol"],
            "model_file": f.attrs["model_file"],
            "model": json.loads(f.attrs["model"]),
            "datasets": [],
        }
        for k in range(int(f.attrs["datasets"])):
            g = f["datasets"][str(k)]
            ds = {
                "source": g.attrs["source"],
                "provenance": json.loads(g.attrs["provenance"]),
                "stage_names": [str(s) for s in g["pairs/stage"].attrs["names"]],
                "status_names": [str(s) for s in g["pairs/status2d"].attrs["names"]],
                "error_columns": [str(s) for s in g["pairs/errors"].attrs["columns"]],
            }
            for name in ("observations", "map2d", "scan3d", "truth", "pairs"):
                ds[name] = _group(g[name])
            out["datasets"].append(ds)
    return out


def cloud(ds, group, k, field="points"):
    """Observation k's rows of a ragged array: `cloud(ds, "map2d", k)` ([n, 2] points of the 2D
    map), `cloud(ds, "scan3d", k)` or `cloud(ds, "scan3d", k, "normals")` ([n, 3])."""
    off = ds[group]["offsets"]
    return ds[group][field][off[k]:off[k + 1]]


def rotation_angle(R):
    """Angle of rotation matrices [..., 3, 3] [rad]."""
    c = (np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def transform_error(A, B):
    """Translation [m] and rotation [rad] between transforms [..., 4, 4]."""
    dt = np.linalg.norm(A[..., :3, 3] - B[..., :3, 3], axis=-1)
    R = np.swapaxes(A[..., :3, :3], -1, -2) @ B[..., :3, :3]
    return dt, rotation_angle(R)


def summary(x):
    lines = [f"{x['format']}, model {x['model_protocol']}"
             + (f" ({x['model_file']})" if x["model_file"] else "")
             + f", {len(x['datasets'])} data set(s)"]
    for k, ds in enumerate(x["datasets"]):
        obs, p = ds["observations"], ds["pairs"]
        n = len(obs["id"])
        lines.append(f"[{k}] {ds['source']}: {n} observations, "
                     f"{len(ds['map2d']['points'])} 2D map points, "
                     f"{len(ds['scan3d']['points'])} 3D points, "
                     f"{len(p['i'])} ordered pairs ({int(p['truth'].sum())} correct)")
        degrees, counts = np.unique(obs["degree"], return_counts=True)
        lines.append("    detected degrees: " +
                     ", ".join(f"{c} of degree {d}" for d, c in zip(degrees, counts)))
        stops = ", ".join(
            f"{name} {int(np.sum((p['stage'] == s) & (p['truth'] == 0)))}/"
            f"{int(np.sum((p['stage'] == s) & (p['truth'] == 1)))}"
            for s, name in enumerate(ds["stage_names"]))
        lines.append(f"    stopped at (incorrect/correct): {stops}")
        reached = (p["truth"] == 1) & (p["stage"] >= ds["stage_names"].index("classifier"))
        if reached.any():
            dt, da = transform_error(p["T_target_source"][reached],
                                     p["T_target_source_truth"][reached])
            lines.append(f"    correct pairs reaching the classifier: {int(reached.sum())}, "
                         f"transform error median {np.median(dt):.4f} m, "
                         f"{np.degrees(np.median(da)):.3f} deg")
    return "\n".join(lines)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: load_export.py FILE.h5")
    print(summary(load(sys.argv[1])))
