#!/usr/bin/env python3
"""The side-pair report of an evaluation (docs/evaluation.md, "Does the model
read the side?").

On an eval.json of a dataset made with `data synth --side_pairs` (whose arm
edit <id> is followed by <id>-pair, the same window's edit of the other arm),
prints per arm family the pairs whose members both / one / neither succeed,
and the members that succeed *and* keep every other joint within 1.5 / 2.5 /
4 cm (the other arm included): a model that reads the side moves the named
arm alone.

  scripts/side_pair_report.py EVAL_JSON [--row NAME]

--row: the name of the model row to read (default: the first model row). A member succeeds when its changed-joint distance
to the target is below the identity row's (the eval's own edit success).
"""
import argparse
import collections
import json
import sys

KEPT_CM = (1.5, 2.5, 4.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("eval_json")
    ap.add_argument("--row", default="")
    a = ap.parse_args()
    try:
        with open(a.eval_json) as f:
            e = json.load(f)
        triplets, rows = e["triplets"], e["rows"]
    except (OSError, ValueError, KeyError) as err:
        sys.exit(f"side_pair_report: {a.eval_json}: not an evaluation ({err})")
    ident = next((r for r in rows if r["name"].startswith("identity (source")), None)
    model = next((r for r in rows if (r["name"] == a.row if a.row else r.get("kind") == "model")), None)
    if ident is None or model is None:
        sys.exit(f"side_pair_report: {a.eval_json}: no identity or model row"
                 + (f" named '{a.row}'" if a.row else ""))
    index = {t["id"]: i for i, t in enumerate(triplets)}

    def ok(i):
        return model["changed_cm"][i] < ident["changed_cm"][i]

    pairs = collections.defaultdict(lambda: [0, 0, 0])
    kept, members = [0] * len(KEPT_CM), 0
    for t in triplets:
        if not t["id"].endswith("-pair") or t["id"][:-5] not in index:
            continue
        first, second = index[t["id"][:-5]], index[t["id"]]
        pairs[t["family"]][2 - ok(first) - ok(second)] += 1
        for i in (first, second):
            members += 1
            for k, cm in enumerate(KEPT_CM):
                kept[k] += ok(i) and model["kept_cm"][i] < cm
    if not members:
        sys.exit(f"side_pair_report: {a.eval_json}: no side pairs among its triplets (made with --side_pairs?)")
    print(f"model row: {model['name']}")
    for family, (both, one, none) in sorted(pairs.items()):
        print(f"{family} pairs: both {both} / one {one} / none {none} succeed, of {both + one + none}")
    print("members that succeed and keep the rest within "
          + " / ".join(f"{cm:g}" for cm in KEPT_CM) + " cm: "
          + " / ".join(str(k) for k in kept) + f" of {members}")


if __name__ == "__main__":
    main()
