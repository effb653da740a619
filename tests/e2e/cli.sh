#!/usr/bin/env bash
# End-to-end checks of the mineloop CLI: help, outputs, determinism, bad input (exit 2,
# nothing written). Usage: cli.sh MINELOOP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
. "$(dirname "$0")/../checks.sh"

for sub in "" generate run survey scan schema train match grade localize report sweep regress export; do
  check "--help $sub" expect_exit 0 "" $sub --help
done

default=$src/scenarios/default.yaml
check "run default" expect_exit 0 "" run "$default" -o "$work/a" --set matcher.training.mines=0
for f in scenario.resolved.yaml plan.json mine.ply map.png summary.json; do
  check "output $f" test -s "$work/a/$f"
done
check "no temp files left" bash -c "! ls -A '$work/a' | grep -q tmp"
# The report of a run: report.md and its figures, drawn from the data under report/.
check "report.md" test -s "$work/a/report.md"
for f in map funnel errors_deg3 classifier roc_pr overlay_correct_match overlay_hardest_false_positive; do
  check "figure $f" test -s "$work/a/figures/$f.png"
done
check "report names its figures" grep -q "figures/roc_pr.png" "$work/a/report.md"
check "report again" expect_exit 0 "" report "$work/a"
check "report of nothing" expect_exit 2 "" report "$work/nothing"
mkdir -p "$work/badrep" && cp -r "$work/a/dataset" "$work/a/summary.json" "$work/a/plan.json" "$work/badrep/"
head -c 300 "$work/a/pairs.csv" >"$work/badrep/pairs.csv"
check "report of a truncated pairs.csv" expect_exit 2 "$work/badrep/report.md" report "$work/badrep"
check "report of a truncated pairs.csv writes no data" test ! -e "$work/badrep/report"
check "rerun" expect_exit 0 "" generate "$default" -o "$work/b" --set matcher.training.mines=0
for f in scenario.resolved.yaml plan.json mine.ply map.png; do
  check "same seed, same bytes: $f" cmp "$work/a/$f" "$work/b/$f"
done
check "seed override" expect_exit 0 "" generate "$default" -o "$work/c" --seed 2
check "different seed, different mine" bash -c "! cmp -s '$work/a/mine.ply' '$work/c/mine.ply'"
check "resolved scenario reproduces" expect_exit 0 "" generate "$work/a/scenario.resolved.yaml" -o "$work/d"
check "resolved gives same plan" cmp "$work/a/plan.json" "$work/d/plan.json"
check "--set" expect_exit 0 "" generate "$default" -o "$work/e" --set mine.cols=2 --set mine.uniform=true
check "--set applied" grep -q '"cols": 2' "$work/e/plan.json"

# `run` on bruceton: the paper's data set from a simulated robot, four training mines, both
# protocols of the matcher.
bru=$src/scenarios/bruceton.yaml
check "run bruceton" expect_exit 0 "" run "$bru" -o "$work/bru1"
for f in dataset/observations.json dataset/pairs_truth.csv dataset/survey.bt dataset/trajectory.csv \
         dataset/map2d_000.pcd dataset/scan3d_045.pcd survey.png summary.json table1.md pairs.csv \
         pairs_in_sample.csv model.json model_in_sample.json training/mine_4/dataset/observations.json; do
  check "run output $f" test -s "$work/bru1/$f"
done
value() { grep "\"$1\":" "$work/bru1/summary.json" | head -1 | sed 's/.*: *//; s/,$//'; }
check "46 observations" test "$(value observations)" = 46
check "2070 ordered pairs" test "$(value ordered_pairs)" = 2070
check "108 correct pairs" test "$(value correct_pairs)" = 108
check "960 pairs of unequal degree" test "$(value unequal_degree_pairs)" = 960
check "pairs_truth.csv rows" test "$(tail -n +2 "$work/bru1/dataset/pairs_truth.csv" | wc -l)" = 2070
check "pairs_truth.csv matches" test "$(tail -n +2 "$work/bru1/dataset/pairs_truth.csv" | grep -c ',1,[01]$')" = 108
check "degree accuracy >= 0.95" awk -v v="$(value degree_accuracy)" 'BEGIN { exit !(v >= 0.95) }'
check "position error median < 0.3 m" awk -v v="$(value position_error_median_m)" 'BEGIN { exit !(v < 0.3) }'
check "radius error median < 0.15 m" awk -v v="$(value radius_error_median_m)" 'BEGIN { exit !(v < 0.15) }'
# The real-time factor is recorded, not asserted: it is the machine's (bench/bench_survey.cpp
# measures it per sensor).
check "real-time factor recorded" awk -v v="$(value real_time_factor)" 'BEGIN { exit !(v > 0) }'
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

# The whole run is deterministic: everything but the wall-clock figures is the same, for every
# built-in matcher graded side by side.
all_matchers=paper,scancontext,gicp,fpfh_ransac,radius_only
small=(--set matcher.training.mines=1 --set mine.cols=2 --matchers "$all_matchers")
check "run small" expect_exit 0 "" run "$default" -o "$work/r1" "${small[@]}"
check "run small again" expect_exit 0 "" run "$default" -o "$work/r2" "${small[@]}"
check "same run, same files" diff -r -x summary.json "$work/r1" "$work/r2"
same_summary() {
  python3 - "$work/r1/summary.json" "$work/r2/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for s in (a, b):
    s.pop("timing_s")
    s["sim"].pop("real_time_factor")
assert a == b
PY
}
check "same run, same summary but the wall clock" same_summary
for m in scancontext gicp fpfh_ransac radius_only; do
  for f in model.json pairs.csv scores.csv model_in_sample.json scores_in_sample.csv; do
    check "side by side: $m $f" test -s "$work/r1/matchers/$m/$f"
  done
done
check "side by side: every matcher graded" python3 - "$work/r1/summary.json" "$all_matchers" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["matcher"] == "paper"
for m in sys.argv[2].split(","):
    for p in ("held_out", "in_sample"):
        g = s["matchers"][m][p]
        assert g["positives"] == s["correct_pairs"], (m, p)
        for k in ("roc_auc", "pr_auc", "max_f1", "recall_at_1", "recall_at_100_precision",
                  "precision_at_100_recall", "operating_point"):
            assert k in g, (m, p, k)
        assert s["timing_s"]["matchers"][m][p]["per_query"] > 0, (m, p)
# The first matcher keeps the keys summary.json has always had.
assert s["held_out"]["funnel"] == s["matchers"]["paper"]["held_out"]["funnel"]
PY
check "side by side: report table" grep -q "| fpfh_ransac | held out |" "$work/r1/report.md"
check "side by side: figures" test -s "$work/r1/figures/matchers_pr.png"
# Global localization: the mapper at the end of the run, for every matcher; `localize` on the
# run's files gives the same bytes; bad input is exit 2 with nothing written.
check "localization of the first matcher" test -s "$work/r1/localization.csv"
for m in scancontext gicp fpfh_ransac radius_only; do
  check "localization: $m" test -s "$work/r1/matchers/$m/localization.csv"
  check "localize $m" expect_exit 0 "" localize "$work/r1" --matcher $m -o "$work/loc-$m"
  check "localize reproduces run: $m" cmp "$work/r1/matchers/$m/localization.csv" "$work/loc-$m/localization.csv"
done
check "localization in the report" grep -q "figures/localization_map_radius_only.png" "$work/r1/report.md"
check "localization figure" test -s "$work/r1/figures/localization.png"
check "localize the first matcher" expect_exit 0 "" localize "$work/r1" -o "$work/loc-paper"
check "localize reproduces run: paper" cmp "$work/r1/localization.csv" "$work/loc-paper/localization.csv"
check "localization in the summary" python3 - "$work/r1/summary.json" "$all_matchers" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for m in sys.argv[2].split(","):
    l = s["matchers"][m]["held_out"]["localization"]
    assert l["arrivals"] == s["observations"], m
    assert 0.0 <= l["truth_posterior"] <= 1.0 + 1e-9, m
    assert l["closures"] + l["true_places"] == l["arrivals"], m
    assert s["timing_s"]["localization"][m]["total"] > 0, m
assert s["localization"] == s["matchers"]["paper"]["held_out"]["localization"]
PY
check "localize with K = 1" expect_exit 0 "" localize "$work/r1" --matcher radius_only --set mapper.max_hypotheses=1 -o "$work/loc-k1"
check "K = 1 keeps one hypothesis" python3 -c "
import csv, sys
rows = list(csv.DictReader(open('$work/loc-k1/localization.csv')))
assert rows and all(r['live_hypotheses'] == '1' for r in rows)"
check "localize without a matcher" expect_exit 0 "" localize "$work/r1" --matcher none -o "$work/loc-none"
check "localize without a matcher: no evidence" python3 -c "
import json
assert json.load(open('$work/loc-none/mapper_input.json'))['evidence'] == []"
check "localize: unknown mapper key" expect_exit 2 "$work/bad-loc1" localize "$work/r1" --set mapper.max_hypothesis=5 -o "$work/bad-loc1"
check "localize: out of range" expect_exit 2 "$work/bad-loc2" localize "$work/r1" --set mapper.max_hypotheses=0 -o "$work/bad-loc2"
check "localize: not a mapper key" expect_exit 2 "$work/bad-loc3" localize "$work/r1" --set mine.cols=3 -o "$work/bad-loc3"
check "localize: unknown matcher" expect_exit 2 "$work/bad-loc4" localize "$work/r1" --matcher nope -o "$work/bad-loc4"
check "localize: no run" expect_exit 2 "$work/bad-loc5" localize "$work/nothing" -o "$work/bad-loc5"
mkdir -p "$work/badloc" && cp -r "$work/r1/dataset" "$work/r1/summary.json" "$work/r1/scenario.resolved.yaml" "$work/r1/model.json" "$work/r1/scores.csv" "$work/badloc/"
head -c 200 "$work/r1/pairs.csv" >"$work/badloc/pairs.csv"
check "localize: truncated pairs.csv" expect_exit 2 "$work/bad-loc6" localize "$work/badloc" -o "$work/bad-loc6"
check "train --matcher" expect_exit 0 "" train "$work/r1/training/mine_1" --matcher radius_only -o "$work/rm/model.json"
check "match with a baseline's model" expect_exit 0 "" match "$work/r1" --model "$work/rm/model.json" -o "$work/rm/out"
check "baseline's match reproduces run" cmp "$work/r1/matchers/radius_only/scores.csv" "$work/rm/out/scores.csv"
check "match --matcher of another model" expect_exit 2 "$work/bad-mm" match "$work/r1" --model "$work/rm/model.json" --matcher paper -o "$work/bad-mm"
check "unknown matcher" expect_exit 2 "$work/bad-matcher" run "$default" -o "$work/bad-matcher" --matchers paper,nope
check "unknown matcher named" grep -q 'unknown matcher "nope"' "$work/last.err"
check "unknown matcher.kind" expect_exit 2 "$work/bad-kind" generate "$default" -o "$work/bad-kind" --set matcher.kind=nope
check "train unknown matcher" expect_exit 2 "$work/bad-train3/model.json" train "$work/r1" --matcher nope -o "$work/bad-train3/model.json"
check "matcher key out of range" expect_exit 2 "$work/bad-sc" generate "$default" -o "$work/bad-sc" --set matcher.scancontext.rings=0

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

# Bad input: exit code 2, a message naming the problem, nothing written.
printf 'mine:\n  rowz: 2\n' >"$work/unknown.yaml"
printf 'mine:\n  rows: two\n' >"$work/type.yaml"
printf 'mine:\n  rows: 0\n' >"$work/range.yaml"
printf 'mine: [1,\n' >"$work/malformed.yaml"
printf 'mine:\n  entry_width: 2.0\n' >"$work/narrow.yaml"
printf 'mine:\n  rows: 2\n  cols: 2\n  variation:\n    position_sigma: 2.0\n  entry_width: 3.0\n' >"$work/overlap.yaml"
for bad in unknown type range malformed narrow overlap; do
  check "bad $bad" expect_exit 2 "$work/bad-$bad" generate "$work/$bad.yaml" -o "$work/bad-$bad"
done
check "unknown key named" bash -c "$bin generate $work/unknown.yaml -o $work/x 2>&1 | grep -q mine.rowz"
check "bad --set" expect_exit 2 "$work/bad-set" generate "$default" -o "$work/bad-set" --set mine.rows=-1
check "missing file" expect_exit 2 "$work/bad-missing" generate "$work/nope.yaml" -o "$work/bad-missing"
check "no subcommand" expect_exit 2 "" 

check "negative seed" expect_exit 2 "$work/bad-seed" generate "$default" -o "$work/bad-seed" --seed -1
check "seed beyond 2^63-1" expect_exit 2 "$work/bad-seed2" generate "$default" -o "$work/bad-seed2" --seed 99999999999999999999999
check "seed not a number" expect_exit 2 "$work/bad-seed3" generate "$default" -o "$work/bad-seed3" --seed 12x
check "largest seed" expect_exit 0 "" generate "$default" -o "$work/seedmax" --seed 9223372036854775807
printf 'mine:\n  rows: {}\n' >"$work/maprows.yaml"
check "map for a value key" expect_exit 2 "$work/bad-maprows" generate "$work/maprows.yaml" -o "$work/bad-maprows"

# A plan from a mine-map file; a bad one exits 2 naming the file and the feature.
check "plan from a file" expect_exit 0 "" generate "$src/scenarios/plan_example.yaml" -o "$work/plan"
check "plan's truth" grep -q '6 of degree 3, 2 of degree 4' "$work/last.out"
check "plan's origin" grep -q '"source"' "$work/plan/plan.json"
mkdir -p "$work/plans"
cat >"$work/plans/pieces.geojson" <<'JSON'
{"type":"FeatureCollection","features":[
{"type":"Feature","properties":{"Layer":"corridors_6"},"geometry":{"type":"LineString","coordinates":[[0,0],[50,0]]}},
{"type":"Feature","properties":{"Layer":"corridors_6"},"geometry":{"type":"LineString","coordinates":[[0,40],[50,40]]}}]}
JSON
printf 'mine:\n  plan:\n    file: plans/pieces.geojson\n' >"$work/pieces.yaml"
check "plan in pieces" expect_exit 2 "$work/bad-pieces" generate "$work/pieces.yaml" -o "$work/bad-pieces"
check "plan in pieces named" grep -q "pieces.geojson: the corridor network is in 2 pieces" "$work/last.err"
printf 'mine:\n  plan:\n    file: plans/none.geojson\n' >"$work/noplan.yaml"
check "plan file missing" expect_exit 2 "$work/bad-noplan" generate "$work/noplan.yaml" -o "$work/bad-noplan"
check "plan units" expect_exit 2 "$work/bad-units" generate "$src/scenarios/plan_example.yaml" \
  -o "$work/bad-units" --set mine.plan.units=yd

# A mine that changes between passes: its truth per stop and per site, the same bytes again.
sweep_base=$src/scenarios/sweeps/base.yaml
chg=(--set mine.changes.curtains=0.5 --set mine.changes.equipment=0.5 --set mine.changes.rubble=0.5
     --set mine.changes.roof_falls=0.5 --set robot.octomap_resolution=0)
check "survey a changing mine" expect_exit 0 "" survey "$sweep_base" -o "$work/chg1" "${chg[@]}"
check "changes.json" grep -q '"present_at_epochs"' "$work/chg1/dataset/changes.json"
check "what changed at each stop" grep -q '"changed_since_last_visit"' "$work/chg1/dataset/observations.json"
check "survey a changing mine again" expect_exit 0 "" survey "$sweep_base" -o "$work/chg2" "${chg[@]}"
check "changing mine, same bytes" diff -r "$work/chg1/dataset" "$work/chg2/dataset"
check "an unchanging mine has no changes.json" test ! -e "$work/bru1/dataset/changes.json"
check "changes out of range" expect_exit 2 "$work/bad-chg" survey "$sweep_base" -o "$work/bad-chg" \
  --set mine.changes.curtains=1.5
check "changes out of range named" grep -q "mine.changes.curtains" "$work/last.err"

# Sensors: one stationary pose in the default mine (entries along y = 2.75 m).
check "scan" expect_exit 0 "" scan "$default" --pose 20,2.75,0 -o "$work/s1"
for f in scan2d.pcd scan2d.ply scan3d.pcd scan3d.ply scan2d.png summary.json; do
  check "scan output $f" test -s "$work/s1/$f"
done
check "scan rerun" expect_exit 0 "" scan "$default" --pose 20,2.75,0 -o "$work/s2"
check "scan same bytes" diff -r "$work/s1" "$work/s2"
check "scan pose outside" expect_exit 2 "$work/bad-pose" scan "$default" --pose 500,3,0 -o "$work/bad-pose"
check "scan pose in pillar" expect_exit 2 "$work/bad-pose2" scan "$default" --pose 12,14,0 -o "$work/bad-pose2"
check "scan bad pose text" expect_exit 2 "$work/bad-pose3" scan "$default" --pose 1,2 -o "$work/bad-pose3"
check "scan zero sigma ok" expect_exit 0 "" scan "$default" --pose 20,2.75,90 -o "$work/s3" --set sensor.range_sigma=0
check "scan negative sigma" expect_exit 2 "$work/bad-sigma" scan "$default" --pose 20,2.75,0 -o "$work/bad-sigma" --set sensor.range_sigma=-0.01
check "scan with a VLP-16 driving" expect_exit 0 "" scan "$default" --pose 20,2.75,0 -o "$work/l1" --sensor vlp16 --speed 2
for f in lidar_vlp16.pcd lidar_vlp16_deskewed.pcd; do check "lidar output $f" test -s "$work/l1/$f"; done
check "lidar fields as the ROS driver's" grep -aq "^FIELDS x y z ring time range" "$work/l1/lidar_vlp16.pcd"
check "lidar ring a 2-byte unsigned" grep -aq "^TYPE F F F U F F" "$work/l1/lidar_vlp16.pcd"
check "scan with a VLP-16 again" expect_exit 0 "" scan "$default" --pose 20,2.75,0 -o "$work/l2" --sensor vlp16 --speed 2
check "lidar same bytes" diff -r "$work/l1" "$work/l2"
check "scan unknown lidar" expect_exit 2 "$work/bad-lidar" scan "$default" --pose 20,2.75,0 -o "$work/bad-lidar" --sensor hdl64
check "scan lidar too fast" expect_exit 2 "$work/bad-lidar2" scan "$default" --pose 20,2.75,0 -o "$work/bad-lidar2" --sensor os1_64 --speed 40
check "scan bad step" expect_exit 2 "$work/bad-step" scan "$default" --pose 20,2.75,0 -o "$work/bad-step" --set sensor.angular_step_deg=0.3

# The sensor list: a lidar-only robot scans and drives through; a mismatched list is refused.
lidar_only=(--set robot.drive_through=true --set 'sensors=[{model: os1_64, mount: {z: 1.2}}]')
check "scan with the sensor list" expect_exit 0 "" scan "$default" --pose 20,2.75,0 -o "$work/l3" "${lidar_only[@]}"
check "scan list writes the lidar" test -s "$work/l3/lidar_os1_64.pcd"
check "scan list has no LMS-200 files" test ! -e "$work/l3/scan3d.pcd"
check "survey driving through" expect_exit 0 "" survey "$default" -o "$work/dt1" "${lidar_only[@]}" --set robot.max_legs=2
check "drive-through data set" test -s "$work/dt1/dataset/scan3d_001.pcd"
check "drive-through resolved list" grep -q "model: os1_64" "$work/dt1/scenario.resolved.yaml"
check "lidar without drive-through" expect_exit 2 "$work/bad-dt" survey "$default" -o "$work/bad-dt" --set 'sensors=[{model: vlp16}]'
check "drive-through without lidar" expect_exit 2 "$work/bad-dt2" survey "$default" -o "$work/bad-dt2" --set robot.drive_through=true
check "sensor list bad mount" expect_exit 2 "$work/bad-dt3" scan "$default" --pose 20,2.75,0 -o "$work/bad-dt3" --set robot.drive_through=true --set 'sensors=[{model: vlp16, mount: {z: 7}}]'

finish
