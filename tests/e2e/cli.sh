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
check "an unchanging mine has no changes.json" test ! -e "$work/a/dataset/changes.json"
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

# A run stopped by a signal leaves no staging directory behind; one killed outright (SIGKILL,
# the out-of-memory killer) leaves one, which the next command in that directory removes.
staged() { ls -d "$1"/.mineloop-staging-* >/dev/null 2>&1; }
stop_run() {  # stop_run SIGNAL DIR: a run of tiny, stopped once its own staging directory is there
  "$bin" run "$src/scenarios/regression/tiny.yaml" -o "$2" >/dev/null 2>&1 &
  local pid=$! n=0
  while ! ls -d "$2"/.mineloop-staging-*-"$pid" >/dev/null 2>&1 && [ $n -lt 600 ]; do
    sleep 0.1
    n=$((n + 1))
  done
  kill -"$1" "$pid"
  wait "$pid" 2>/dev/null
  return 0
}
stopped_clean() { stop_run "$1" "$2" && ! staged "$2"; }
stopped_staged() { stop_run "$1" "$2" && staged "$2"; }
check "SIGTERM: no staging left" stopped_clean TERM "$work/sig1"
check "SIGKILL: the staging stays" stopped_staged KILL "$work/sig2"
check "the next command removes it" stopped_clean TERM "$work/sig2"

finish
