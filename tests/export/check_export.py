#!/usr/bin/python3
"""Checks a `mineloop export` file against the data set it was made from, independently of the
C++ code: shapes against observations.json and the PCD files, labels against pairs_truth.csv,
the truth transforms recomputed from observations.json's truth poses, rotations orthonormal,
and the matcher's transform of correct pairs close to the truth.

Usage: check_export.py FILE.h5 DATASET_DIR PROTOCOL   (exit 0 when every check passes)
"""
import csv
import json
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "results"))
from load_export import load, cloud, transform_error  # noqa: E402

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def read_pcd(path):
    """Header fields and, for DATA binary, the points as a structured array."""
    with open(path, "rb") as f:
        header = {}
        while True:
            line = f.readline().decode("ascii").strip()
            if line.startswith("#") or not line:
                continue
            key, _, value = line.partition(" ")
            header[key] = value.split()
            if key == "DATA":
                break
        data = f.read()
    fields = header["FIELDS"]
    types = {("F", "4"): "<f4", ("F", "8"): "<f8", ("U", "1"): "u1", ("I", "4"): "<i4"}
    dtype = np.dtype([(name, types[(t, s)])
                      for name, t, s in zip(fields, header["TYPE"], header["SIZE"])])
    points = int(header["POINTS"][0])
    rows = np.frombuffer(data, dtype, count=points) if header["DATA"][0] == "binary" else None
    return header, rows


def rpy_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll), as observations.json's poses are written."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def main(path, dataset_dir, protocol):
    x = load(path)
    check(x["format"] == "mineloop.export/1", "format attribute")
    check(x["model_protocol"] == protocol, f"model_protocol {x['model_protocol']} != {protocol}")
    check(x["model"].get("format") == "mineloop.model/1", "the model is a mineloop model")
    check(len(x["datasets"]) == 1, "one data set")
    ds = x["datasets"][0]
    obs, s3, tr, p = ds["observations"], ds["scan3d"], ds["truth"], ds["pairs"]

    doc = json.load(open(os.path.join(dataset_dir, "observations.json")))["observations"]
    n = len(doc)
    check(n > 2, "a data set of more than two observations")
    for name, a in [("observations/id", obs["id"]), ("observations/degree", obs["degree"]),
                    ("observations/radius_m", obs["radius_m"]), ("truth/degree", tr["degree"]),
                    ("truth/junction", tr["junction"])]:
        check(a.shape == (n,), f"{name} shape {a.shape}")
    check(obs["node_local"].shape == (n, 2), "observations/node_local shape")
    check(obs["odom_local"].shape == (n, 3), "observations/odom_local shape")
    for name in ("T_world_vehicle", "T_world_node"):
        check(tr[name].shape == (n, 4, 4), f"truth/{name} shape")
    check(np.array_equal(obs["id"], [o["id"] for o in doc]), "ids")
    check(np.array_equal(obs["degree"], [o["degree"] for o in doc]), "detected degrees")
    check(np.allclose(obs["radius_m"], [o["radius_m"] for o in doc], rtol=0, atol=1e-12),
          "radii")
    check(np.allclose(obs["node_local"], [o["node_local"] for o in doc], rtol=0, atol=1e-12),
          "node_local")
    check(np.allclose(obs["odom_local"],
                      [[o["odom_local"][k] for k in ("x", "y", "yaw")] for o in doc],
                      rtol=0, atol=1e-12), "odom_local")
    check(np.array_equal(tr["degree"], [o["truth"]["degree"] for o in doc]), "true degrees")
    check(np.array_equal(tr["junction"], [o["truth"]["junction"] for o in doc]), "junctions")

    # Ragged arrays: offsets against observations.json's counts and the PCD headers; the
    # points themselves against the PCD data.
    for group, count_key, file_key, dim in [("map2d", "map2d_points", "map2d", 2),
                                            ("scan3d", "scan3d_points", "scan3d", 3)]:
        g = ds[group]
        counts = np.array([o[count_key] for o in doc])
        check(g["offsets"].shape == (n + 1,) and g["offsets"][0] == 0, f"{group}/offsets shape")
        check(np.array_equal(np.diff(g["offsets"]), counts), f"{group} counts vs observations.json")
        check(g["points"].shape == (counts.sum(), dim) and g["points"].dtype == np.float32,
              f"{group}/points shape {g['points'].shape}")
        for k, o in enumerate(doc):
            header, rows = read_pcd(os.path.join(dataset_dir, o[file_key]))
            check(int(header["POINTS"][0]) == counts[k], f"{o[file_key]} POINTS vs observations.json")
            if rows is None:
                continue
            axes = ["x", "y", "z"][:dim]
            want = np.stack([rows[a] for a in axes], axis=1)
            check(np.array_equal(cloud(ds, group, k), want), f"{group} points of observation {k}")
            if group == "scan3d":
                normals = np.stack([rows["normal_" + a] for a in axes], axis=1)
                check(np.array_equal(cloud(ds, group, k, "normals"), normals),
                      f"scan3d normals of observation {k}")
    check(s3["normals"].shape == s3["points"].shape, "scan3d/normals shape")
    unit = np.linalg.norm(s3["normals"], axis=1)
    check(np.allclose(unit, 1.0, atol=1e-3), "scan3d normals are unit vectors")

    # Pairs: every ordered pair i != j, i major, j minor; labels from pairs_truth.csv.
    P = n * (n - 1)
    for name in ("i", "j", "truth", "stage", "has2d", "has3d", "status2d", "status3d", "xi2d",
                 "xi3d", "probability"):
        check(p[name].shape == (P,), f"pairs/{name} shape {p[name].shape}")
    check(p["errors"].shape == (P, 4), "pairs/errors shape")
    check(p["T_target_source"].shape == (P, 4, 4), "pairs/T_target_source shape")
    check(p["T_target_source_truth"].shape == (P, 4, 4), "pairs/T_target_source_truth shape")
    ii, jj = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    off = ii != jj
    check(np.array_equal(p["i"], ii[off]) and np.array_equal(p["j"], jj[off]), "pair order")
    index = {int(o["id"]): k for k, o in enumerate(doc)}
    label = np.full((n, n), -1)
    with open(os.path.join(dataset_dir, "pairs_truth.csv")) as f:
        for row in csv.DictReader(f):
            label[index[int(row["i"])], index[int(row["j"])]] = int(row["match"])
    check(np.array_equal(p["truth"], label[p["i"], p["j"]]), "labels vs pairs_truth.csv")
    check(p["truth"].sum() > 0, "some correct pairs")
    check(ds["stage_names"] == ["degree", "radius", "mse2d", "classifier", "accepted"],
          f"stage names {ds['stage_names']}")
    check(ds["error_columns"] == ["radius_diff_m", "mse2d_m2", "mse3d_m2", "normal_angle_rad"],
          f"error columns {ds['error_columns']}")
    check(p["stage"].min() >= 0 and p["stage"].max() <= 4, "stage values")
    check(np.all((p["probability"] >= 0) & (p["probability"] <= 1)), "probabilities in [0, 1]")
    check(np.all(p["has3d"] <= p["has2d"]), "has3d only with has2d")
    check(np.all(p["has2d"][p["stage"] >= 3] == 1), "every pair past the 2D MSE has a 2D result")
    check(np.all((p["status2d"] >= 0) == (p["stage"] >= 2)), "status2d of the pairs aligned in 2D")
    check(np.all((p["status3d"] >= 0) == (p["stage"] >= 3)), "status3d of the pairs aligned in 3D")
    accept = x["model"]["settings"]["accept_probability"]
    check(np.array_equal(p["stage"] == 4, (p["has3d"] == 1) & (p["probability"] >= accept)),
          "accepted pairs are those with P >= accept_probability")

    # Truth poses and transforms, recomputed: T_world_node = T_world_vehicle * Translation(
    # node_local.x, node_local.y, 0), T_j_i = T_world_node_j^-1 * T_world_node_i.
    T_wn = np.zeros((n, 4, 4))
    for k, o in enumerate(doc):
        v = o["truth"]["T_world_vehicle"]
        T_wv = np.eye(4)
        T_wv[:3, :3] = rpy_matrix(v["roll"], v["pitch"], v["yaw"])
        T_wv[:3, 3] = [v["x"], v["y"], v["z"]]
        check(np.allclose(tr["T_world_vehicle"][k], T_wv, rtol=0, atol=1e-12),
              f"truth/T_world_vehicle of observation {k}")
        node = np.eye(4)
        node[:2, 3] = o["node_local"]
        T_wn[k] = T_wv @ node
        # The node placed with the true planar pose is observations.json's node_world.
        check(np.allclose(T_wn[k, :2, 3], o["truth"]["node_world"], atol=0.05),
              f"node_world of observation {k}")
    check(np.allclose(tr["T_world_node"], T_wn, rtol=0, atol=1e-12), "truth/T_world_node")
    correct = np.flatnonzero(p["truth"] == 1)
    k = correct[0]
    a, b = p["i"][k], p["j"][k]
    T_ji = np.linalg.inv(T_wn[b]) @ T_wn[a]
    check(np.allclose(p["T_target_source_truth"][k], T_ji, rtol=0, atol=1e-9),
          f"truth transform of correct pair ({a}, {b})")
    T_all = np.linalg.inv(T_wn[p["j"]]) @ T_wn[p["i"]]
    check(np.allclose(p["T_target_source_truth"], T_all, rtol=0, atol=1e-9),
          "truth transform of every pair")

    # Every transform rigid: orthonormal rotation, det +1, last row 0 0 0 1.
    for name, T in [("truth/T_world_vehicle", tr["T_world_vehicle"]),
                    ("truth/T_world_node", tr["T_world_node"]),
                    ("pairs/T_target_source_truth", p["T_target_source_truth"]),
                    ("pairs/T_target_source", p["T_target_source"])]:
        R = T[:, :3, :3]
        check(np.allclose(np.swapaxes(R, 1, 2) @ R, np.eye(3), atol=1e-6), f"{name} orthonormal")
        check(np.allclose(np.linalg.det(R), 1.0, atol=1e-6), f"{name} det +1")
        check(np.allclose(T[:, 3], [0, 0, 0, 1]), f"{name} last row")

    # The matcher's transform of correct pairs that reached the classifier, against the truth.
    reached = np.flatnonzero((p["truth"] == 1) & (p["stage"] >= 3))
    check(len(reached) > 0, "correct pairs reached the classifier")
    if len(reached):
        dt, da = transform_error(p["T_target_source"][reached],
                                 p["T_target_source_truth"][reached])
        close = (dt < 0.05) & (da < np.radians(2.0))
        print(f"{len(reached)} correct pairs reached the classifier: transform error median "
              f"{np.median(dt):.4f} m, {np.degrees(np.median(da)):.3f} deg; "
              f"{int(close.sum())} within 5 cm and 2 deg")
        check(np.median(dt) < 0.05 and np.median(da) < np.radians(2.0),
              "matcher transform of correct pairs close to the truth (median)")
        check(close.mean() >= 0.8, "most correct pairs within 5 cm and 2 deg")
    print(f"{path}: {n} observations, {P} pairs ({len(correct)} correct): "
          f"{'FAILED ' + str(len(failures)) + ' check(s)' if failures else 'every check passed'}")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: check_export.py FILE.h5 DATASET_DIR PROTOCOL")
    sys.exit(main(*sys.argv[1:]))
