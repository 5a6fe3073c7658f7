#!/usr/bin/env bash
# scripts/make_model --dry-run: the recipe it prints is consistent — every
# config it trains reads a dataset the recipe makes (the first config, and
# the tables, runs/mix-s21), each fine-tune starts from the checkpoint of the
# run before it, a continued stage resumes a copy of the run before it under
# a config with that run's seed, batch size and dataset, and the tables
# measure the last checkpoint (or the bundle with --tables-only).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(scripts/make_model --dry-run)
fail() { echo "make_model_check: $*" >&2; echo "$out" >&2; exit 1; }
mapfile -t made < <(grep -o -- 'data synth --sources [^ ]* --out [^ ]*' <<<"$out" | awk '{print $NF}')
data=${made[0]:-}
[[ $data == runs/mix-s21 ]] || fail "the first data synth writes '$data', not runs/mix-s21"
mapfile -t configs < <(grep -o -- 'train --config [^ ]*' <<<"$out" | awk '{print $3}')
(( ${#configs[@]} >= 1 )) || fail "no training command"
prev=""
for c in "${configs[@]}"; do
  [[ -f $c ]] || fail "$c does not exist"
  name=$(basename "$c" .json)
  grep -q -- "--config $c --out runs/$name" <<<"$out" || fail "$c is not trained into runs/$name"
  if grep -q -- "--config $c --out runs/$name --resume" <<<"$out"; then
    # A continued stage: a copy of the previous run, resumed; the trainer
    # refuses another seed or batch size, and another dataset's statistics.
    [[ -n $prev ]] || fail "$c, the first of the chain, resumes"
    grep -q -- "cp -r runs/$prev runs/$name" <<<"$out" || fail "$c resumes runs/$name, which is not a copy of runs/$prev"
    python3 - "$c" "assets/train/$prev.json" <<'PY' || fail "$c does not keep $prev's seed, batch size and dataset"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
sys.exit(0 if all(a.get(k) == b.get(k) for k in ("seed", "batch_size", "dataset")) else 1)
PY
    prev=$name
    continue
  fi
  ds=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["dataset"])' "$c")
  if [[ -z $prev ]]; then
    [[ $ds == ../../$data ]] || fail "$c, the first of the chain, reads $ds, not ../../$data"
  else
    found=0
    for d in "${made[@]}"; do [[ $ds == ../../$d ]] && found=1; done
    (( found )) || fail "$c reads $ds, which the recipe does not make (${made[*]})"
  fi
  init=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("init_from", ""))' "$c")
  if [[ -z $prev ]]; then
    [[ -z $init ]] || fail "$c, the first of the chain, starts from $init (it must start from scratch)"
  else
    [[ $init == ../../runs/$prev/checkpoint ]] || fail "$c starts from '$init', not runs/$prev's checkpoint"
  fi
  prev=$name
done
grep -q -- "eval --model runs/$prev/checkpoint --dataset $data --split test --limit 1024 --sampling dpmpp2m-20" <<<"$out" ||
  fail "the eval does not measure runs/$prev/checkpoint on 1,024 test triplets"
grep -q -- "probe --model runs/$prev/checkpoint --sampling dpmpp2m-20 --seeds 1" <<<"$out" || fail "no probe of the last checkpoint"
tables=$(scripts/make_model --dry-run --tables-only)
grep -q -- "train --config" <<<"$tables" && fail "--tables-only trains"
grep -q -- "--side_pairs" <<<"$tables" && fail "--tables-only makes the fine-tune's data"
grep -q -- "probe --model assets/models/default" <<<"$tables" || fail "--tables-only does not measure the bundle"
echo "make_model_check: the recipe of ${#configs[@]} stage(s) is consistent"
