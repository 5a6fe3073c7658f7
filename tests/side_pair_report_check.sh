#!/usr/bin/env bash
# scripts/side_pair_report.py on a hand-made eval.json: two raise_arm pairs
# (one with both members succeeding, one with neither) and a lower_arm pair
# with one; members count as kept by their kept-joint error; no pairs and a
# file that is not an evaluation are clear errors.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "side_pair_report_check: $*" >&2; exit 1; }
python3 - "$tmp/eval.json" <<'PY'
import json, sys
ids = ["a", "a-pair", "b", "b-pair", "c", "c-pair", "d"]
fam = ["raise_arm"] * 4 + ["lower_arm"] * 2 + ["turn_left"]
trip = [{"id": i, "family": f, "instruction": "x"} for i, f in zip(ids, fam)]
ident = {"name": "identity (source)", "kind": "reference", "changed_cm": [10] * 7, "kept_cm": [0] * 7}
model = {"name": "m", "kind": "model", "changed_cm": [2, 3, 12, 11, 4, 15, 1], "kept_cm": [1, 3, 1, 1, 5, 1, 0]}
json.dump({"triplets": trip, "rows": [{"name": "ground truth", "kind": "reference"}, ident, model]}, open(sys.argv[1], "w"))
PY
out=$(python3 scripts/side_pair_report.py "$tmp/eval.json") || fail "failed: $out"
grep -q "raise_arm pairs: both 1 / one 0 / none 1 succeed, of 2" <<<"$out" || fail "raise_arm: $out"
grep -q "lower_arm pairs: both 0 / one 1 / none 0 succeed, of 1" <<<"$out" || fail "lower_arm: $out"
# Succeeding members: a (kept 1), a-pair (3), c (5): within 1.5 / 2.5 / 4 cm -> 1 / 1 / 2 of 6.
grep -q "within 1.5 / 2.5 / 4 cm: 1 / 1 / 2 of 6" <<<"$out" || fail "kept: $out"
python3 -c "import json; e = json.load(open('$tmp/eval.json')); e['triplets'] = e['triplets'][6:]; e['rows'][1]['changed_cm'] = [10]; e['rows'][2]['changed_cm'] = [1]; e['rows'][2]['kept_cm'] = [0]; json.dump(e, open('$tmp/nopairs.json', 'w'))"
python3 scripts/side_pair_report.py "$tmp/nopairs.json" 2> "$tmp/err" && fail "no pairs passed"
grep -q "no side pairs" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
echo '{"x": 1}' > "$tmp/bad.json"
python3 scripts/side_pair_report.py "$tmp/bad.json" 2> "$tmp/err" && fail "a non-evaluation passed"
grep -q "not an evaluation" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
echo "side_pair_report_check: ok"
