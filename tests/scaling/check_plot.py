#!/usr/bin/python3
"""plot_scaling.py on made-up ladders whose stage times follow known powers of the mine size:
the exponents it prints must be those powers; a missing or malformed input exits 2 and writes
nothing. Usage: check_plot.py SOURCE_DIR WORK_DIR"""
import json
import os
import shutil
import subprocess
import sys

src, work = sys.argv[1], sys.argv[2]
plot = os.path.join(src, "results", "plot_scaling.py")
shutil.rmtree(work, ignore_errors=True)


def ladder(d, powers, retrieval):
    os.makedirs(os.path.join(d, "items"))
    for k, n in enumerate([10, 40, 160]):
        obs = 4 * n
        pairs = obs * (obs - 1)
        funnel = [{"stage": "original", "correct": 3 * obs, "incorrect": pairs - 3 * obs},
                  {"stage": "degree", "correct": 3 * obs, "incorrect": pairs // 2},
                  {"stage": "radius", "correct": 3 * obs, "incorrect": pairs // 4}]
        if retrieval:
            funnel.append({"stage": "retrieval", "correct": 3 * obs, "incorrect": 16 * obs})
        funnel += [{"stage": "mse2d", "correct": 3 * obs, "incorrect": 8 * obs},
                   {"stage": "classifier", "correct": 2 * obs, "incorrect": obs}]
        t = {stage: 0.01 * n ** p for stage, p in powers.items()}
        item = {"item": k, "junctions": n, "observations": obs, "row": [],
                "funnels": {"held_out": funnel},
                "localization": {"truth_on_top": True},
                "timing_s": {"generation": t["generation"], "survey": t["survey"],
                             "training_surveys": 5.0, "held_out": {"train": 7.0,
                                                                   "match_total": t["match"]},
                             "localization_total": t["mapper"],
                             "peak_rss_mb": {"survey": 10.0 * n, "matching": 20.0 * n}}}
        with open(os.path.join(d, "items", f"item_{k:04d}.json"), "w") as f:
            json.dump(item, f)


ladder(os.path.join(work, "a"), {"generation": 1.0, "survey": 1.0, "match": 1.25,
                                 "mapper": 2.0}, True)
ladder(os.path.join(work, "b"), {"generation": 1.0, "survey": 1.0, "match": 2.0,
                                 "mapper": 2.0}, False)
out = os.path.join(work, "fig")
subprocess.run([sys.executable, plot, os.path.join(work, "a"), "--baseline",
                os.path.join(work, "b"), "-o", out], check=True)
md = open(os.path.join(out, "scaling.md")).read()
assert os.path.getsize(os.path.join(out, "scaling.png")) > 10000
lines = [l for l in md.splitlines() if l.startswith("Fitted exponents")]
assert len(lines) == 2, md
with_r, without = lines
for want in ("generation 1.00", "survey 1.00", "matching the test mine 1.25", "mapper 2.00",
             "training (fixed size) 0.00"):
    assert want in with_r, (want, with_r)
assert "matching the test mine 2.00" in without, without
assert "| 160 | 640 |" in md and "1920 / 1920" in md, md  # junctions, observations; kept

# Bad input: exit 2, one line naming the file, nothing written.
os.makedirs(os.path.join(work, "bad", "items"))
with open(os.path.join(work, "bad", "items", "item_0000.json"), "w") as f:
    f.write("{not json")
for args in ([os.path.join(work, "nothing")], [os.path.join(work, "bad")]):
    r = subprocess.run([sys.executable, plot, *args, "-o", os.path.join(work, "badout")],
                       capture_output=True, text=True)
    assert r.returncode == 2, (args, r.returncode, r.stderr)
    assert "plot_scaling.py: " in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not os.path.exists(os.path.join(work, "badout", "scaling.md"))
print("plot_scaling: exponents of known powers recovered; bad input exits 2")
