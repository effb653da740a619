#!/usr/bin/env python3
"""A matcher from outside mineloop: reads the HDF5 export, scores every ordered pair with a
simple rule, and writes the scores.csv that `mineloop grade` grades.

The rule: each observation's 2D local map, centred on its detected Voronoi node, becomes a
histogram of the points' distances from the node (rotation invariant: no alignment needed);
two observations of equal detected degree score the cosine similarity of their histograms,
pairs of unequal degree are not compared (-inf). A pair is accepted when its score reaches
--accept. Only what the robot sensed is read (observations/, map2d/); truth/ and the paper
matcher's pairs/ values are not.

Usage: radial_histogram_matcher.py EXPORT.h5 -o scores.csv [--accept 0.97] [--dataset 0]
Needs Debian's python3-numpy and python3-h5py.
"""
import argparse
import math
import sys

import h5py
import numpy as np

BINS = np.linspace(0.0, 10.0, 41)  # [m] distance from the node, 25 cm bins


def histograms(group):
    """One normalised radial histogram per observation."""
    node = group["observations/node_local"][:]
    points = group["map2d/points"][:]
    offsets = group["map2d/offsets"][:]
    out = []
    for k in range(len(node)):
        p = points[offsets[k]:offsets[k + 1]] - node[k]
        h, _ = np.histogram(np.hypot(p[:, 0], p[:, 1]), bins=BINS)
        h = h.astype(float)
        out.append(h / max(np.linalg.norm(h), 1e-12))
    return np.array(out)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("export")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--accept", type=float, default=0.97)
    ap.add_argument("--dataset", type=int, default=0)
    a = ap.parse_args(argv)
    with h5py.File(a.export, "r") as f:
        g = f[f"datasets/{a.dataset}"]
        ids = g["observations/id"][:]
        degree = g["observations/degree"][:]
        h = histograms(g)
    with open(a.out, "w") as out:
        out.write("i,j,score,accepted\n")
        for i in range(len(ids)):
            for j in range(len(ids)):
                if i == j:
                    continue
                s = float(h[i] @ h[j]) if degree[i] == degree[j] else -math.inf
                out.write(f"{ids[i]},{ids[j]},{s!r},{int(s >= a.accept)}\n")
    print(f"scored {len(ids) * (len(ids) - 1)} ordered pairs into {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
