#!/usr/bin/env bash
# End-to-end checks of the paper's chain on bruceton: `run` (Table 1 held out and in sample),
# `train` and `match` from the files alone, retrieval, shards and mpirun merging into one
# process's bytes, a robot's data set, bad matcher input.
# Usage: bruceton.sh MINELOOP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
. "$(dirname "$0")/../checks.sh"

# `run` on bruceton: the paper's data set from a simulated robot, four training mines, both
# protocols of the matcher.
bru=$src/scenarios/bruceton.yaml
check "run bruceton" expect_exit 0 "" run "$bru" -o "$work/bru1"
for f in dataset/observations.json dataset/pairs_truth.csv dataset/survey.bt dataset/trajectory.csv \
         dataset/map2d_000.pcd dataset/scan3d_045.pcd survey.png summary.json table1.md pairs.csv \
         pairs_in_sample.csv model.json model_in_sample.json training/mine_4/dataset/observations.json; do
  check "run output $f" test -s "$work/bru1/$f"
done
# A key of summary.json by its dotted path (survey.ordered_pairs).
value() {
  python3 -c 'import json, sys
v = json.load(open(sys.argv[1]))
for k in sys.argv[2].split("."): v = v.get(k, "") if isinstance(v, dict) else ""
print(v)' "$work/bru1/summary.json" "$1"
}
check "46 observations" test "$(value observations)" = 46
check "2070 ordered pairs" test "$(value survey.ordered_pairs)" = 2070
check "108 correct pairs" test "$(value correct_pairs)" = 108
check "960 pairs of unequal degree" test "$(value survey.unequal_degree_pairs)" = 960
check "pairs_truth.csv rows" test "$(tail -n +2 "$work/bru1/dataset/pairs_truth.csv" | wc -l)" = 2070
check "pairs_truth.csv matches" test "$(tail -n +2 "$work/bru1/dataset/pairs_truth.csv" | grep -c ',1,[01]$')" = 108
check "degree accuracy >= 0.95" awk -v v="$(value detection.degree_accuracy)" 'BEGIN { exit !(v >= 0.95) }'
check "position error median < 0.3 m" awk -v v="$(value detection.position_error_median_m)" 'BEGIN { exit !(v < 0.3) }'
check "radius error median < 0.15 m" awk -v v="$(value detection.radius_error_median_m)" 'BEGIN { exit !(v < 0.15) }'
# The real-time factor is recorded, not asserted: it is the machine's (bench/bench_survey.cpp
# measures it per sensor).
check "real-time factor recorded" awk -v v="$(value sim.real_time_factor)" 'BEGIN { exit !(v > 0) }'
check "truth kept apart" bash -c "grep -c '\"truth\"' '$work/bru1/dataset/observations.json' | grep -qx 46"
# Only the four visits of the varied X J7 place the node more than 0.3 m off (a crib splits
# its GVD); props and cribs near the T junctions no longer do.
few_outliers() {
  python3 - "$work/bru1/dataset/observations.json" <<'PY'
import json, sys
obs = json.load(open(sys.argv[1]))["observations"]
off = [o["truth"]["position_error_m"] for o in obs if o["truth"]["position_error_m"] > 0.3]
assert len(off) <= 4, off
PY
}
check "at most 4 nodes more than 0.3 m off" few_outliers
check "pairs.csv rows" test "$(tail -n +2 "$work/bru1/pairs.csv" | wc -l)" = 2070
# The funnel: Table 1's stages in order, never growing, starting from the paper's counts.
funnel_ok() {  # funnel_ok PROTOCOL
  python3 - "$work/bru1/summary.json" "$1" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))[sys.argv[2]]["funnel"]
assert [r["stage"] for r in f] == ["original", "degree", "radius", "mse2d", "classifier"], f
assert (f[0]["incorrect"], f[0]["correct"]) == (1962, 108), f[0]
assert f[1]["incorrect"] == 1002, f[1]
for a, b in zip(f, f[1:]):
    assert b["incorrect"] <= a["incorrect"] and b["correct"] <= a["correct"], (a, b)
PY
}
check "held-out funnel" funnel_ok held_out
check "in-sample funnel" funnel_ok in_sample
check "table1 beside the paper" grep -q '| Logistic regression | 23 | 108 |' "$work/bru1/table1.md"
# The issue's target, held out: all 108 correct pairs kept, at most 23 incorrect ones.
held_out_target() {
  python3 - "$work/bru1/summary.json" <<'PY'
import json, sys
last = json.load(open(sys.argv[1]))["held_out"]["funnel"][-1]
assert last["stage"] == "classifier" and last["correct"] == 108 and last["incorrect"] <= 23, last
PY
}
check "held out: 108 correct, <= 23 incorrect" held_out_target
# train + match reproduce run's held-out protocol from the files alone (bruceton.yaml's
# matcher keys given as --set).
check "train" expect_exit 0 "" train "$work/bru1/training/mine_1" "$work/bru1/training/mine_2" \
  "$work/bru1/training/mine_3" "$work/bru1/training/mine_4/dataset" -o "$work/m/model.json" \
  --set matcher.robust_phi=true --set matcher.cv_missed_cost=10
check "match" expect_exit 0 "" match "$work/bru1" --model "$work/m/model.json" -o "$work/m/out"
check "match reproduces run" cmp "$work/bru1/pairs.csv" "$work/m/out/pairs.csv"
# Retrieval before registration (k = 8, the scale ladder's): the same model with the stage on
# keeps every correct pair of bruceton, and every pair it does not stop is the same as without.
python3 - "$work/m/model.json" "$work/m/model_k8.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["settings"]["retrieval"] = {"k": 8, "range_m": 15.0, "ring_width_m": 0.25, "cell_m": 0.1,
                              "radius_weight_per_m": 4.0}
json.dump(m, open(sys.argv[2], "w"))
PY
check "match with retrieval" expect_exit 0 "" match "$work/bru1" --model "$work/m/model_k8.json" -o "$work/m/k8"
retrieval_keeps_the_funnel() {
  python3 - "$work/bru1/pairs.csv" "$work/m/k8/pairs.csv" "$work/m/k8/summary.json" <<'PY'
import csv, json, sys
off = list(csv.DictReader(open(sys.argv[1])))
on = list(csv.DictReader(open(sys.argv[2])))
assert len(off) == len(on) == 2070, (len(off), len(on))
stopped = 0
for a, b in zip(off, on):
    assert (a["i"], a["j"]) == (b["i"], b["j"])
    if b["stage"] == "retrieval":
        assert a["stage"] not in ("degree", "radius"), a
        assert a["truth"] == "0", ("a correct pair stopped by retrieval", a)
        stopped += 1
    else:
        assert a == b, (a, b)
funnel = {r["stage"]: r for r in json.load(open(sys.argv[3]))["matchers"]["paper"]["model"]["funnel"]}
assert funnel["retrieval"]["correct"] == funnel["radius"]["correct"] == 108, funnel
assert funnel["radius"]["incorrect"] - funnel["retrieval"]["incorrect"] == stopped > 0, funnel
PY
}
check "retrieval keeps every correct pair, the rest unchanged" retrieval_keeps_the_funnel
# One data set's matching split across processes merges into the bytes of one process: three
# shards run one after the other (the last one merges), then mpirun -np 2.
check "match shard 2/3" expect_exit 0 "" match "$work/bru1" --model "$work/m/model_k8.json" \
  -o "$work/m/k8s" --shard 2/3
check "shard 2/3 alone does not merge" test ! -e "$work/m/k8s/pairs.csv"
for part in 0 1; do
  check "match shard $part/3" expect_exit 0 "" match "$work/bru1" --model "$work/m/model_k8.json" \
    -o "$work/m/k8s" --shard $part/3
done
mpi_flags=(--oversubscribe)
if [ "$(id -u)" -eq 0 ]; then mpi_flags+=(--allow-run-as-root); fi
check "match under mpirun -np 2" mpirun "${mpi_flags[@]}" -np 2 "$bin" match "$work/bru1" \
  --model "$work/m/model_k8.json" -o "$work/m/k8mpi"
for d in k8s k8mpi; do
  for f in pairs.csv scores.csv table1.md; do
    check "$d/$f as one process's" cmp "$work/m/k8/$f" "$work/m/$d/$f"
  done
  check "$d summary as one process's" python3 -c "
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
for s in (a, b): s.pop('timing_s')
assert a == b" "$work/m/k8/summary.json" "$work/m/$d/summary.json"
  check "$d no staging left" bash -c "! ls -A '$work/m/$d' | grep -q staging"
done
check "match --shard out of range" expect_exit 2 "$work/bad-shard" match "$work/bru1" \
  --model "$work/m/model_k8.json" -o "$work/bad-shard" --shard 3/3
check "merge of a part from another model" bash -c "
  cp -r '$work/m/k8s' '$work/m/k8x' && rm '$work/m/k8x/shards/part_1_of_3.'* &&
  '$bin' match '$work/bru1' --model '$work/m/model.json' -o '$work/m/k8x' --shard 1/3 \
    >/dev/null 2>'$work/m/k8x.err'; [ \$? -eq 2 ] && grep -q 'made from another model' '$work/m/k8x.err'"
# A data set from a real robot: no truth, PCDs in ascii and binary_compressed (PCL's reader).
check "match a robot's data set" expect_exit 0 "" match "$src/tests/data/robot_dataset" \
  --model "$work/m/model.json" -o "$work/robot"
check "robot's data set unlabelled" grep -q '"labelled": false' "$work/robot/summary.json"
check "robot's data set: every pair" test "$(tail -n +2 "$work/robot/scores.csv" | wc -l)" = 12
check "survey only" expect_exit 0 "" survey "$bru" -o "$work/bru2"
check "same seed, same data set" diff -r "$work/bru1/dataset" "$work/bru2/dataset"
check "same seed, same survey picture" cmp "$work/bru1/survey.png" "$work/bru2/survey.png"
check "survey bad key" expect_exit 2 "$work/bad-survey" survey "$bru" -o "$work/bad-survey" --set robot.odometry.distance_eror=0.1
check "survey bad value" expect_exit 2 "$work/bad-survey2" survey "$bru" -o "$work/bad-survey2" --set robot.speed=-1


# Bad matcher input: exit 2, nothing written.
printf '{"format": "mineloop.model/1"}' >"$work/model-bad.json"
check "match bad model" expect_exit 2 "$work/bad-match" match "$work/bru1" --model "$work/model-bad.json" -o "$work/bad-match"
printf 'not json' >"$work/model-text.json"
sed 's/"phi_fit": "robust"/"phi_fit": "median"/' "$work/m/model.json" >"$work/model-fit.json"
check "match unknown phi_fit" expect_exit 2 "$work/bad-match5" match "$work/bru1" --model "$work/model-fit.json" -o "$work/bad-match5"
check "match corrupt model" expect_exit 2 "$work/bad-match2" match "$work/bru1" --model "$work/model-text.json" -o "$work/bad-match2"
check "match no data set" expect_exit 2 "$work/bad-match3" match "$work/nothing" --model "$work/m/model.json" -o "$work/bad-match3"
check "train no data set" expect_exit 2 "$work/bad-train/model.json" train "$work/nothing" -o "$work/bad-train/model.json"
check "train bad key" expect_exit 2 "$work/bad-train2/model.json" train "$work/bru1" -o "$work/bad-train2/model.json" --set mine.rows=3
mkdir -p "$work/corrupt/dataset" && cp "$work/bru1/dataset/observations.json" "$work/corrupt/dataset/"
head -c 100 "$work/bru1/dataset/map2d_000.pcd" >"$work/corrupt/dataset/map2d_000.pcd"
check "match corrupt data set" expect_exit 2 "$work/bad-match4" match "$work/corrupt" --model "$work/m/model.json" -o "$work/bad-match4"

finish
