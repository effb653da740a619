#!/usr/bin/env bash
# The regression suite: a scenario of scenarios/regression/ run end to end, its funnels
# compared with the committed reference (results/reference/regression/NAME.json) within the
# tolerances of `mineloop regress` (the difference is printed as a table), for every built-in
# matcher graded side by side.
set -euo pipefail
BIN="$1"
SRC="$2"
OUT="$3"
NAME="$4"
rm -rf "$OUT/$NAME"
mkdir -p "$OUT"
"$BIN" run "$SRC/scenarios/regression/$NAME.yaml" -o "$OUT/$NAME" --no-report \
  --matchers paper,scancontext,gicp,fpfh_ransac,radius_only >"$OUT/$NAME.log"
"$BIN" regress "$OUT/$NAME" --reference "$SRC/results/reference/regression/$NAME.json"
