#!/usr/bin/env bash
# The regression suite must catch a broken matcher: thresholds learnt from the median instead of the largest correct value (recall drops)
# and a classifier that keeps everything (false positives rise) each fail `mineloop regress`
# against the committed reference of the tiny scenario, on the rows that changed.
set -euo pipefail
BIN="$1"
SRC="$2"
OUT="$3"
REF="$SRC/results/reference/regression/tiny.json"
mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }

degraded() {
  local name="$1" row="$2"
  shift 2
  rm -rf "$OUT/$name"
  "$BIN" run "$SRC/scenarios/regression/tiny.yaml" -o "$OUT/$name" --no-report \
    --matchers paper,scancontext,gicp,fpfh_ransac,radius_only "$@" >"$OUT/$name.log"
  set +e
  "$BIN" regress "$OUT/$name" --reference "$REF" >"$OUT/$name.table"
  local rc=$?
  set -e
  cat "$OUT/$name.table"
  [ $rc -eq 1 ] || fail "$name ($*): regress exited $rc, not 1"
  grep -q "| $row .*\*\*FAIL\*\*" "$OUT/$name.table" || fail "$name: row '$row' not marked FAIL"
}
degraded broken_threshold "held_out radius correct" --set matcher.threshold_quantile=0.5
degraded accept_all "in_sample classifier incorrect" --set matcher.accept_probability=0
echo "regression suite: both degradations caught"
