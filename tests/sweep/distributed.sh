#!/usr/bin/env bash
# A sweep gives the same merged bytes whatever the split: one item at a time, shards run one
# after the other, `mpirun -np 2`, and a re-run after a lost item (a crash) that finishes only
# what is missing. Also: bad sweep files exit 2 and write nothing.
set -euo pipefail
BIN="$1"
SRC="$2"
OUT="$3"
rm -rf "$OUT"
mkdir -p "$OUT"
SWEEP="$SRC/tests/sweep/tiny_sweep.yaml"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$BIN" sweep "$SWEEP" -o "$OUT/serial" --jobs 1 >"$OUT/serial.log"

"$BIN" sweep "$SWEEP" -o "$OUT/shards" --shard 1/2 >"$OUT/shard1.log"
[ ! -e "$OUT/shards/sweep.csv" ] || fail "shard 1/2 merged before shard 0/2 ran"
grep -q "not finished yet" "$OUT/shard1.log" || fail "shard 1/2 did not say items are left"
"$BIN" sweep "$SWEEP" -o "$OUT/shards" --shard 0/2 >"$OUT/shard0.log"

mpi_flags=(--oversubscribe)
if [ "$(id -u)" -eq 0 ]; then mpi_flags+=(--allow-run-as-root); fi
mpirun "${mpi_flags[@]}" -np 2 "$BIN" sweep "$SWEEP" -o "$OUT/mpi" >"$OUT/mpi.log"
grep -q "\[1/2\] item 1" "$OUT/mpi.log" || fail "rank 1 did not run item 1"

for d in shards mpi; do
  for f in sweep.csv sweep.json sweep.md sweep.png; do
    cmp -s "$OUT/serial/$f" "$OUT/$d/$f" || fail "$d/$f differs from the single-process run"
  done
done
[ "$(wc -l <"$OUT/serial/sweep.csv")" -eq 3 ] || fail "sweep.csv should have a header and 2 rows"

# A lost item and a stale temporary file (a crash mid-write): the re-run runs only that item.
rm "$OUT/shards/items/item_0001.json" "$OUT/shards/sweep.csv"
echo '{"half": ' >"$OUT/shards/items/.item_0001.json.tmp"
"$BIN" sweep "$SWEEP" -o "$OUT/shards" >"$OUT/resume.log"
grep -q "1 run here, 1 already finished" "$OUT/resume.log" || fail "re-run did not skip the finished item"
cmp -s "$OUT/serial/sweep.csv" "$OUT/shards/sweep.csv" || fail "resumed sweep.csv differs"

# An item file from another sweep is refused, not silently merged.
sed -e 's/0.03/0.04/' -e "s|^base: .*|base: $SRC/scenarios/regression/tiny.yaml|" "$SWEEP" >"$OUT/other.yaml"
set +e
"$BIN" sweep "$OUT/other.yaml" -o "$OUT/shards" >"$OUT/other.log" 2>&1
rc=$?
set -e
[ $rc -eq 2 ] || fail "items of another sweep: exit $rc, not 2"
grep -q "different sweep" "$OUT/other.log" || fail "no message about a different sweep"

# Bad sweep files: exit 2, a message naming the problem, no output directory.
bad() {
  local name="$1" text="$2" want="$3"
  printf '%s\n' "$text" >"$OUT/$name.yaml"
  set +e
  "$BIN" sweep "$OUT/$name.yaml" -o "$OUT/bad_$name" >"$OUT/$name.log" 2>&1
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, not 2"
  grep -q "$want" "$OUT/$name.log" || fail "$name: message lacks '$want': $(cat "$OUT/$name.log")"
  [ ! -e "$OUT/bad_$name" ] || fail "$name: wrote $OUT/bad_$name"
}
bad unknown_key "$(printf "name: x\nbase: $SRC/scenarios/regression/tiny.yaml\nparamters: []")" 'unknown key "paramters"'
bad no_values "$(printf "name: x\nbase: $SRC/scenarios/regression/tiny.yaml\nparameters:\n  - key: sensor.range_sigma\n    values: []")" 'non-empty list'
bad bad_value "$(printf "name: x\nbase: $SRC/scenarios/regression/tiny.yaml\nparameters:\n  - key: sensor.range_sigma\n    values: [-1]")" 'sensor.range_sigma'
bad bad_key "$(printf "name: x\nbase: $SRC/scenarios/regression/tiny.yaml\nparameters:\n  - key: sensor.no_such_key\n    values: [1]")" 'no_such_key'
bad malformed "$(printf "name: [x\nbase: $SRC/scenarios/regression/tiny.yaml")" 'malformed YAML'
bad zip_lengths "$(printf "name: x\nbase: $SRC/scenarios/regression/tiny.yaml\nzip: true\nparameters:\n  - key: mine.rows\n    values: [1, 2]\n  - key: mine.cols\n    values: [1, 2, 3]")" 'as many values as the first (2)'
bad zip_not_bool "$(printf "name: x\nbase: $SRC/scenarios/regression/tiny.yaml\nzip: yes please\nparameters:\n  - key: mine.rows\n    values: [1]")" '"zip" must be true or false'
# zip: the parameters vary together, so two lists of three values are three items, not nine.
printf "name: z\nbase: $SRC/scenarios/regression/tiny.yaml\nzip: true\nparameters:\n  - key: mine.rows\n    values: [1, 2, 3]\n  - key: mine.cols\n    values: [3, 2, 1]\n" >"$OUT/zip.yaml"
"$BIN" sweep "$OUT/zip.yaml" --dry-run | grep -q "3 items" || fail "zip: not 3 items"
set +e
"$BIN" sweep "$SWEEP" -o "$OUT/bad_shard" --shard 2/2 >"$OUT/shard.log" 2>&1
rc=$?
set -e
[ $rc -eq 2 ] || fail "--shard 2/2: exit $rc, not 2"
echo "sweep distribution: serial, shards, mpirun -np 2 and resume give identical bytes"
