#!/usr/bin/env bash
# The export round trip: survey the default scenario, export it (in-sample model), read the
# file back in Python (h5py + numpy only) and check it against the data set's own files; the
# same export with a given model; bad input (exit 2, no file written).
# Usage: roundtrip.sh MINELOOP SOURCE_DIR WORK_DIR
set -u
bin=$1 src=$2 work=$3
py=/usr/bin/python3  # Debian's, with h5py and numpy
rm -rf "$work" && mkdir -p "$work"
. "$(dirname "$0")/../checks.sh"
no_temp_files() { ! find "$work" -name '*.tmp' | grep -q .; }

check "survey" expect_exit 0 "" survey "$src/scenarios/default.yaml" -o "$work/survey"
check "export, in-sample model" expect_exit 0 "" export "$work/survey" -o "$work/x.h5"
cat "$work/last.out"
check "x.h5 written" test -s "$work/x.h5"
check "no temporary file left" no_temp_files
check "the file against the data set" \
  "$py" "$src/tests/export/check_export.py" "$work/x.h5" "$work/survey/dataset" in_sample
check "load_export.py summary" "$py" "$src/results/load_export.py" "$work/x.h5"
# The snippet of docs/export.md, run on this file.
awk '/^```python/ { on = 1; next } /^```/ { on = 0 } on' "$src/docs/export.md" |
  sed "s#\"x.h5\"#\"$work/x.h5\"#" >"$work/snippet.py"
check "docs/export.md snippet found" grep -q "$work/x.h5" "$work/snippet.py"
check "docs/export.md snippet" "$py" "$work/snippet.py"

# With a given model: trained on the same data set with the same settings, so the same
# pipeline values as the in-sample export.
check "train" expect_exit 0 "" train "$work/survey" -o "$work/model.json"
check "export, given model" \
  expect_exit 0 "" export "$work/survey/dataset" -o "$work/given/y.h5" --model "$work/model.json"
check "given: the file against the data set" \
  "$py" "$src/tests/export/check_export.py" "$work/given/y.h5" "$work/survey/dataset" given
check "given: same pipeline values as in sample" "$py" - "$work/x.h5" "$work/given/y.h5" <<'EOF'
import sys
import h5py
import numpy as np
a, b = (h5py.File(p, "r")["datasets/0/pairs"] for p in sys.argv[1:3])
sys.exit(0 if all(np.array_equal(a[k][()], b[k][()]) for k in a) else 1)
EOF

# Bad input: exit 2, nothing written.
mkdir -p "$work/unlabelled" "$work/corrupt"
cp "$work/survey/dataset/"* "$work/unlabelled/" && rm "$work/unlabelled/pairs_truth.csv"
cp "$work/survey/dataset/"* "$work/corrupt/"
head -c 2000 "$work/survey/dataset/observations.json" >"$work/corrupt/observations.json"
echo "not a model" >"$work/bad_model.json"
check "missing data set" expect_exit 2 "$work/bad1.h5" export "$work/missing" -o "$work/bad1.h5"
check "missing data set: named" grep -q "$work/missing" "$work/last.err"
check "unlabelled data set" expect_exit 2 "$work/bad2.h5" export "$work/unlabelled" -o "$work/bad2.h5"
check "unlabelled: named" grep -q "pairs_truth.csv" "$work/last.err"
check "corrupt observations" expect_exit 2 "$work/bad3.h5" export "$work/corrupt" -o "$work/bad3.h5"
check "corrupt: named" grep -q "observations.json" "$work/last.err"
check "bad model file" expect_exit 2 "$work/bad4.h5" \
  export "$work/survey" -o "$work/bad4.h5" --model "$work/bad_model.json"
check "bad model: named" grep -q "bad_model.json" "$work/last.err"
check "unwritable output" expect_exit 2 "" export "$work/survey" -o "$work/x.h5/z.h5"
check "non-matcher --set" expect_exit 2 "$work/bad5.h5" \
  export "$work/survey" -o "$work/bad5.h5" --set mine.cols=3
check "no temporary file left after errors" no_temp_files

finish
