#!/usr/bin/env bash
# scripts/swap_sides.py: the copy names the other side in every arm
# instruction and nowhere else, shares the tensors, and loads as a dataset.
# Usage: swap_sides_check.sh MOTIONEDIT_TRAIN
set -euo pipefail
train=$1
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "swap_sides_check: $*" >&2; exit 1; }
"$train" data synth --out "$tmp/ds" --pairs 38 --seed 3 --progress=false >/dev/null
python3 scripts/swap_sides.py "$tmp/ds" "$tmp/swapped" > "$tmp/log" || fail "$(cat "$tmp/log")"
grep -q "instructions swapped" "$tmp/log" || fail "no summary: $(cat "$tmp/log")"
python3 - "$tmp/ds/manifest.json" "$tmp/swapped/manifest.json" <<'PY' || fail "manifests differ wrongly"
import json, sys
a, b = (json.load(open(p))["samples"] for p in sys.argv[1:3])
assert len(a) == len(b)
swapped = 0
for x, y in zip(a, b):
    xi, yi = x["instruction"].lower(), y["instruction"].lower()
    if x["family"] in ("raise_arm", "lower_arm") and ("left" in xi or "right" in xi):
        assert xi != yi, x
        assert ("left" in xi) == ("right" in yi) and ("right" in xi) == ("left" in yi), (x, y)
        assert {k: v for k, v in x.items() if k != "instruction"} == {k: v for k, v in y.items() if k != "instruction"}
        swapped += 1
    else:
        assert x == y, (x, y)
assert swapped >= 2, swapped
PY
[[ $(stat -c %i "$tmp/ds/data.safetensors") == $(stat -c %i "$tmp/swapped/data.safetensors") ]] ||
  fail "data.safetensors is not hard-linked"
"$train" data stats "$tmp/swapped" > "$tmp/stats" || fail "the copy does not load: $(cat "$tmp/stats")"
python3 scripts/swap_sides.py "$tmp/ds" "$tmp/swapped" 2> "$tmp/err" && fail "overwrote an existing folder"
grep -q "exists" "$tmp/err" || fail "no clear error for an existing folder: $(cat "$tmp/err")"
echo "swap_sides_check: ok"
