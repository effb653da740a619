#!/usr/bin/env bash
# A matcher from outside, graded like the built-in ones: survey the default scenario, export it
# to HDF5, score every pair with docs/examples/radial_histogram_matcher.py (numpy + h5py),
# grade its scores.csv; the same with the paper matcher's own scores.csv must reproduce its
# figures exactly; bad score files: exit 2, nothing written.
# Usage: run.sh MINELOOP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
py=/usr/bin/python3  # Debian's, with h5py and numpy
rm -rf "$work" && mkdir -p "$work"
. "$(dirname "$0")/../checks.sh"

check "survey" expect_exit 0 "" survey "$src/scenarios/default.yaml" -o "$work/survey"
check "export" expect_exit 0 "" export "$work/survey" -o "$work/x.h5"
check "the example scores every pair" \
  "$py" "$src/docs/examples/radial_histogram_matcher.py" "$work/x.h5" -o "$work/scores.csv"
check "grade" expect_exit 0 "" grade "$work/survey" --scores "$work/scores.csv" --name radial \
  -o "$work/graded"
cat "$work/last.out"
check "graded figures" "$py" - "$work/graded/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
g = s["matchers"]["radial"]["scores"]
assert s["format"] == "mineloop.grade/1" and g["positives"] == s["correct_pairs"], g
assert 0.5 < g["roc_auc"] <= 1.0 and 0.0 < g["pr_auc"] <= 1.0, g
assert g["operating_point"]["tp"] + g["operating_point"]["fn"] == g["positives"], g
PY
check "graded report" test -s "$work/graded/report.md"
check "graded figures drawn" test -s "$work/graded/figures/matchers_pr.png"

# The paper matcher's own scores through `grade`: the same figures as `match` wrote.
check "train" expect_exit 0 "" train "$work/survey" -o "$work/model.json"
check "match" expect_exit 0 "" match "$work/survey" --model "$work/model.json" -o "$work/m"
check "grade the paper's scores" expect_exit 0 "" grade "$work/survey" \
  --scores "$work/m/scores.csv" --name paper -o "$work/gp"
check "grade reproduces the paper's figures" "$py" - "$work/m/summary.json" "$work/gp/summary.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1]))["matchers"]["paper"]["model"]
b = json.load(open(sys.argv[2]))["matchers"]["paper"]["scores"]
keys = ["positives", "negatives", "roc_auc", "pr_auc", "max_f1", "max_f1_threshold",
        "recall_at_100_precision", "precision_at_100_recall", "recall_at_1", "queries",
        "operating_point", "transform_error"]
diff = [k for k in keys if a[k] != b[k]]
assert not diff, {k: (a[k], b[k]) for k in diff}
PY

# The outside program at the map level: its scores of a run's training mines calibrate it,
# and the mapper runs on its scores of the test mine (the smallest mine with a loop).
check "run tiny" expect_exit 0 "" run "$src/scenarios/regression/tiny.yaml" -o "$work/run" \
  --no-report --matchers radius_only
mkdir -p "$work/training"
for mine in "$work"/run/training/mine_*; do
  k=$(basename "$mine")
  check "export $k" expect_exit 0 "" export "$mine" -o "$work/$k.h5"
  check "score $k" "$py" "$src/docs/examples/radial_histogram_matcher.py" "$work/$k.h5" \
    -o "$work/training/$k.csv"
done
check "export the run" expect_exit 0 "" export "$work/run" -o "$work/run.h5"
check "score the run" "$py" "$src/docs/examples/radial_histogram_matcher.py" "$work/run.h5" \
  -o "$work/run_scores.csv"
check "grade at the map level" expect_exit 0 "" grade "$work/run" --scores "$work/run_scores.csv" \
  --training-scores "$work/training" --name radial -o "$work/gmap"
check "the mapper on the outside scores" "$py" - "$work/gmap/summary.json" "$work/gmap/localization.csv" <<'PY'
import csv, json, sys
g = json.load(open(sys.argv[1]))["matchers"]["radial"]["scores"]
loc, cal = g["localization"], g["calibration"]
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == loc["arrivals"] > 0, (len(rows), loc)
assert cal["first_compared"] == 0 and "platt" in cal["degrees"]["0"], cal
assert loc["truth_contradicted_at"] is None, loc
PY
cp "$work/training/mine_1.csv" "$work/mine_9.csv"
check "a training file that names no mine" expect_exit 2 "$work/bad0" grade "$work/run" \
  --scores "$work/run_scores.csv" --training-scores "$work/mine_9.csv" -o "$work/bad0"
check "the file named" grep -q 'mine_9.csv: "mine_9" is no training mine' "$work/last.err"
check "training scores need a run" expect_exit 2 "$work/bad00" grade "$work/survey" \
  --scores "$work/scores.csv" --training-scores "$work/training" -o "$work/bad00"

# Bad score files: exit 2, the line named, nothing written.
head -n 20 "$work/scores.csv" >"$work/short.csv"
check "missing pairs" expect_exit 2 "$work/bad1" grade "$work/survey" --scores "$work/short.csv" -o "$work/bad1"
check "missing pairs named" grep -q "no score for the pair" "$work/last.err"
{ cat "$work/scores.csv"; sed -n 2p "$work/scores.csv"; } >"$work/dup.csv"
check "duplicate pair" expect_exit 2 "$work/bad2" grade "$work/survey" --scores "$work/dup.csv" -o "$work/bad2"
check "duplicate pair named" grep -q "given again" "$work/last.err"
sed '3s/^0,/999,/' "$work/scores.csv" >"$work/unknown.csv"
check "unknown id" expect_exit 2 "$work/bad3" grade "$work/survey" --scores "$work/unknown.csv" -o "$work/bad3"
check "unknown id named" grep -q "line 3: unknown observation id 999" "$work/last.err"
sed '4s/,[^,]*,\([01]\)$/,high,\1/' "$work/scores.csv" >"$work/nan.csv"
check "not a number" expect_exit 2 "$work/bad4" grade "$work/survey" --scores "$work/nan.csv" -o "$work/bad4"
check "not a number named" grep -q 'line 4: "high" is not a number' "$work/last.err"
finish
