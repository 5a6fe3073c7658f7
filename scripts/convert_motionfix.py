#!/usr/bin/python3
"""Convert the released MotionFix dataset into motionedit's dataset format.

Input: the MotionFix joblib file (a dict keyed by sample id; each value has
motion_source / motion_target, each with rots [T,66] axis-angle, trans [T,3] and
joint_positions [T,22,3], plus text) and its splits.json ({"train": [ids],
"val": [...], "test": [...]}).

Output: DIR/manifest.json + DIR/data.safetensors (docs/formats.md, "Dataset
files") with the 207-dim features of every source and target, computed with the
formulas of docs/motion-representation.md; joint positions [141:207] come from
MotionFix's own joint_positions (the subjects' real body shapes). Labels and
Soft-DTW targets are then added by the C++ tool:

    scripts/convert_motionfix.py motionfix.pth.tar splits.json out/ \
        --targets build/bin/motionedit-train

Uses Debian's python3-numpy and python3-joblib (run with /usr/bin/python3).
"""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys

import joblib
import numpy as np

FEATURE_DIMS = 207


def axis_angle_to_matrix(aa):
    """[..., 3] axis-angle -> [..., 3, 3] rotation matrices (Rodrigues)."""
    aa = np.asarray(aa, dtype=np.float64)
    theta2 = np.sum(aa * aa, axis=-1, keepdims=True)
    theta = np.sqrt(theta2)
    small = theta < 1e-4
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta2 / 6.0, np.sin(theta) / safe)
    b = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(theta)) / np.where(small, 1.0, theta2))
    x, y, z = aa[..., 0], aa[..., 1], aa[..., 2]
    zero = np.zeros_like(x)
    k = np.stack([zero, -z, y, z, zero, -x, -y, x, zero], axis=-1).reshape(aa.shape[:-1] + (3, 3))
    eye = np.broadcast_to(np.eye(3), k.shape)
    return eye + a[..., None] * k + b[..., None] * (k @ k)


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    out[..., 0, 0], out[..., 0, 1] = c, -s
    out[..., 1, 0], out[..., 1, 1] = s, c
    out[..., 2, 2] = 1.0
    return out


def six_d(m):
    """First two rows of each matrix, row 0 then row 1: [..., 6]."""
    return m[..., :2, :].reshape(m.shape[:-2] + (6,))


def heading_of(root):
    forward = root[..., :, 2]
    fx, fy = forward[..., 0], forward[..., 1]
    up = root[..., :, 1]
    vertical = fx * fx + fy * fy < 1e-12
    sign = np.where(root[..., 2, 2] > 0, -1.0, 1.0)
    fx = np.where(vertical, up[..., 0] * sign, fx)
    fy = np.where(vertical, up[..., 1] * sign, fy)
    return np.remainder(np.arctan2(fy, fx) + np.pi / 2 + np.pi, 2 * np.pi) - np.pi


def wrap(a):
    return np.remainder(a + np.pi, 2 * np.pi) - np.pi


def encode(rots, trans, joints):
    """MotionFix arrays -> [T, 207] float32 features (docs/motion-representation.md)."""
    rots = np.asarray(rots, dtype=np.float64).reshape(-1, 22, 3)
    trans = np.asarray(trans, dtype=np.float64).reshape(-1, 3)
    joints = np.asarray(joints, dtype=np.float64).reshape(-1, 22, 3)
    n = rots.shape[0]
    if n == 0 or trans.shape[0] != n or joints.shape[0] != n:
        raise ValueError(f"inconsistent lengths: rots {rots.shape[0]}, trans {trans.shape[0]}, joints {joints.shape[0]}")
    if not (np.isfinite(rots).all() and np.isfinite(trans).all() and np.isfinite(joints).all()):
        raise ValueError("non-finite values")
    mats = axis_angle_to_matrix(rots)
    root = mats[:, 0]
    heading = heading_of(root)
    out = np.zeros((n, FEATURE_DIMS), dtype=np.float64)
    delta = np.zeros((n, 3))
    delta[0] = [0.0, 0.0, trans[0, 2]]
    if n > 1:
        step = trans[1:] - trans[:-1]
        delta[1:] = np.einsum("nij,nj->ni", rot_z(-heading[:-1]), step)
    out[:, 0:3] = delta
    out[:, 3:9] = six_d(rot_z(-heading) @ root)
    dh = np.zeros(n)
    dh[1:] = wrap(heading[1:] - heading[:-1])
    out[:, 9:15] = six_d(rot_z(dh))
    out[:, 15:141] = six_d(mats[:, 1:]).reshape(n, 126)
    rel = joints - joints[:, :1]
    out[:, 141:207] = np.einsum("nij,nkj->nki", rot_z(-heading), rel).reshape(n, 66)
    return out.astype(np.float32)


def write_safetensors(path, tensors, metadata):
    """Minimal safetensors writer: sorted names, 8-byte aligned header."""
    header = {"__metadata__": metadata}
    offset = 0
    blobs = []
    for name in sorted(tensors):
        arr = np.ascontiguousarray(tensors[name])
        dtype = {np.dtype("float32"): "F32", np.dtype("float64"): "F64", np.dtype("uint8"): "U8"}[arr.dtype]
        data = arr.astype(arr.dtype.newbyteorder("<"), copy=False).tobytes()
        header[name] = {"dtype": dtype, "shape": list(arr.shape), "data_offsets": [offset, offset + len(data)]}
        offset += len(data)
        blobs.append(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * ((8 - len(text) % 8) % 8)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)
    os.replace(tmp, path)


def motion_arrays(entry, key, sample_id):
    m = entry.get(key)
    if not isinstance(m, dict):
        raise ValueError(f"sample {sample_id}: missing '{key}'")
    for field in ("rots", "trans", "joint_positions"):
        if field not in m:
            raise ValueError(f"sample {sample_id}: '{key}' has no '{field}'")
    rots = np.asarray(m["rots"])
    if rots.ndim != 2 or rots.shape[1] != 66:
        raise ValueError(f"sample {sample_id}: '{key}.rots' must be [T, 66], got {list(rots.shape)}")
    return m["rots"], m["trans"], m["joint_positions"]


def convert(data_path, splits_path, out_dir, fps=30.0):
    data = joblib.load(data_path)
    if not isinstance(data, dict):
        raise ValueError(f"{data_path}: expected a dict keyed by sample id")
    with open(splits_path) as f:
        splits = json.load(f)
    split_of = {}
    for split, ids in splits.items():
        for i in ids:
            split_of[str(i)] = split
    samples, src_rows, tgt_rows = [], [], []
    s_start = t_start = 0
    for sample_id in sorted(data, key=str):
        entry = data[sample_id]
        sid = str(sample_id)
        text = entry.get("text", "")
        if isinstance(text, (list, tuple)):
            text = text[0] if text else ""
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"sample {sid}: empty or missing text")
        src = encode(*motion_arrays(entry, "motion_source", sid))
        tgt = encode(*motion_arrays(entry, "motion_target", sid))
        samples.append({
            "id": sid, "split": split_of.get(sid, "train"), "instruction": text.strip(),
            "family": "", "action": "", "phrasing": -1, "held_out_phrasing": False,
            "source": {"start": s_start, "frames": len(src)},
            "target": {"start": t_start, "frames": len(tgt)},
        })
        src_rows.append(src)
        tgt_rows.append(tgt)
        s_start += len(src)
        t_start += len(tgt)
    if not samples:
        raise ValueError(f"{data_path}: no samples")
    tmp = out_dir.rstrip("/") + ".tmp-convert"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    write_safetensors(os.path.join(tmp, "data.safetensors"),
                      {"source_features": np.concatenate(src_rows), "target_features": np.concatenate(tgt_rows)},
                      {"format": "motionedit-dataset"})
    manifest = {"format": "motionedit-dataset", "version": 1, "origin": "motionfix", "fps": fps,
                "feature_dims": FEATURE_DIMS, "seed": 0, "labels": None,
                "similarity_classes": ["kept", "partial", "changed"], "softdtw": None,
                "num_samples": len(samples), "samples": samples}
    with open(os.path.join(tmp, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    shutil.rmtree(out_dir, ignore_errors=True)
    os.replace(tmp, out_dir)
    return len(samples)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("data", help="MotionFix joblib file")
    p.add_argument("splits", help="MotionFix splits.json")
    p.add_argument("out", help="output dataset directory")
    p.add_argument("--fps", type=float, default=30.0, help="frame rate of the MotionFix motions (30)")
    p.add_argument("--targets", metavar="MOTIONEDIT_TRAIN",
                   help="path of motionedit-train: also compute labels and Soft-DTW targets")
    args = p.parse_args(argv)
    try:
        n = convert(args.data, args.splits, args.out, args.fps)
    except (OSError, ValueError, KeyError) as e:
        print(f"convert_motionfix: error: {e}", file=sys.stderr)
        return 1
    print(f"converted {n} samples into {args.out}")
    if args.targets:
        return subprocess.call([args.targets, "data", "targets", args.out, "--progress=false"])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
