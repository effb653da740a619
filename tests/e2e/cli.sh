#!/usr/bin/env bash
# End-to-end checks of the mineloop CLI: help, outputs, determinism, bad input (exit 2,
# nothing written). Usage: cli.sh MINELOOP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fails=0 passes=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; fails=$((fails + 1)); fi
}
expect_exit() {  # expect_exit CODE OUTDIR ARGS... : exit code, and OUTDIR not created
  local want=$1 out=$2; shift 2
  "$bin" "$@" >"$work/last.out" 2>"$work/last.err"
  local got=$?
  [ "$got" -eq "$want" ] || { echo "exit $got, wanted $want: $*"; cat "$work/last.err"; return 1; }
  [ -z "$out" ] || [ ! -e "$out" ] || { echo "$out was written"; return 1; }
}

for sub in "" generate run schema; do
  check "--help $sub" expect_exit 0 "" $sub --help
done

default=$src/scenarios/default.yaml
check "run default" expect_exit 0 "" run "$default" -o "$work/a"
for f in scenario.resolved.yaml plan.json mine.ply map.png summary.json; do
  check "output $f" test -s "$work/a/$f"
done
check "no temp files left" bash -c "! ls -A '$work/a' | grep -q tmp"
check "rerun" expect_exit 0 "" generate "$default" -o "$work/b"
check "same seed, same bytes" diff -r "$work/a" "$work/b"
check "seed override" expect_exit 0 "" generate "$default" -o "$work/c" --seed 2
check "different seed, different mine" bash -c "! cmp -s '$work/a/mine.ply' '$work/c/mine.ply'"
check "resolved scenario reproduces" expect_exit 0 "" generate "$work/a/scenario.resolved.yaml" -o "$work/d"
check "resolved gives same plan" cmp "$work/a/plan.json" "$work/d/plan.json"
check "--set" expect_exit 0 "" generate "$default" -o "$work/e" --set mine.cols=2 --set mine.uniform=true
check "--set applied" grep -q '"cols": 2' "$work/e/plan.json"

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

echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
