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

for sub in "" generate run scan schema; do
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

check "negative seed" expect_exit 2 "$work/bad-seed" generate "$default" -o "$work/bad-seed" --seed -1
printf 'mine:\n  rows: {}\n' >"$work/maprows.yaml"
check "map for a value key" expect_exit 2 "$work/bad-maprows" generate "$work/maprows.yaml" -o "$work/bad-maprows"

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
check "scan bad step" expect_exit 2 "$work/bad-step" scan "$default" --pose 20,2.75,0 -o "$work/bad-step" --set sensor.angular_step_deg=0.3

echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
