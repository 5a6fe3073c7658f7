#!/usr/bin/env python3
"""Copy of a dataset whose instructions name the other side.

The side-swap test (docs/evaluation.md "Does the model read the side?"):
evaluate a model on a dataset and on this copy. A model that reads the
instruction's side word fails the swapped triplets (it edits the side the
instruction now names, the ground truth the other); one that takes the side
from the source passes them about as often as before.

    scripts/swap_sides.py DATASET OUT [--families raise_arm,lower_arm]

Only manifest.json is rewritten ("left" <-> "right" in the instructions of
the named families); data.safetensors is hard-linked (copied where a link
cannot be made), so the copy costs no disk. Standard library only.
"""
import argparse
import json
import os
import re
import shutil
import sys

SIDE = re.compile(r"\b(left|right)\b", re.IGNORECASE)


def swap(text):
    def other(m):
        word = m.group(0)
        new = "right" if word.lower() == "left" else "left"
        return new.capitalize() if word[0].isupper() else new
    return SIDE.sub(other, text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("out")
    ap.add_argument("--families", default="raise_arm,lower_arm",
                    help="comma-separated edit families whose instructions are swapped")
    args = ap.parse_args()
    families = {f for f in args.families.split(",") if f}
    src_manifest = os.path.join(args.dataset, "manifest.json")
    try:
        with open(src_manifest) as f:
            manifest = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"swap_sides: {src_manifest}: {e}")
    if os.path.exists(args.out):
        sys.exit(f"swap_sides: {args.out} exists; remove it first")
    changed = 0
    for s in manifest.get("samples", []):
        if s.get("family") in families:
            new = swap(s["instruction"])
            changed += new != s["instruction"]
            s["instruction"] = new
    if changed == 0:
        sys.exit(f"swap_sides: no instruction of {sorted(families)} names a side in {args.dataset}")
    os.makedirs(args.out)
    data = os.path.join(args.dataset, "data.safetensors")
    try:
        os.link(data, os.path.join(args.out, "data.safetensors"))
    except OSError:
        shutil.copyfile(data, os.path.join(args.out, "data.safetensors"))
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    print(f"{changed} instructions swapped; wrote {args.out}")


if __name__ == "__main__":
    main()
