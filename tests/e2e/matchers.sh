#!/usr/bin/env bash
# End-to-end checks of every built-in matcher side by side on a small mine: the whole run
# deterministic, the mapper at its end, `localize`, `train`/`match` with a baseline, bad matcher
# names and keys. Usage: matchers.sh MINELOOP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
. "$(dirname "$0")/../checks.sh"

default=$src/scenarios/default.yaml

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

finish
