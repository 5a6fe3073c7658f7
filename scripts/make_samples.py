#!/usr/bin/python3
"""Writes the hand-written sample motions of assets/samples/ (AMASS-style .npz).

These motions are written directly as SMPL joint angles by this script, not by
the project's synthetic generator, so they test that the model handles motions
it was not trained on. AMASS conventions: SMPL+H `poses` (N x 156 axis-angle,
root first), `trans` (N x 3, metres, z up), `mocap_framerate` 60, `betas`,
`gender`. Deterministic; run with /usr/bin/python3 (needs numpy):

    scripts/make_samples.py assets/samples
"""
import json
import math
import os
import sys

import numpy as np

FPS = 60.0
J = {"pelvis": 0, "l_hip": 1, "r_hip": 2, "spine1": 3, "l_knee": 4, "r_knee": 5, "spine2": 6,
     "l_ankle": 7, "r_ankle": 8, "spine3": 9, "neck": 12, "l_shoulder": 16, "r_shoulder": 17,
     "l_elbow": 18, "r_elbow": 19}


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def axis_angle(r):
    angle = math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2)))
    if angle < 1e-9:
        return np.zeros(3)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return v / (2 * math.sin(angle)) * angle


PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]


def rodrigues(v):
    angle = np.linalg.norm(v)
    if angle < 1e-12:
        return np.eye(3)
    k = v / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def joint_positions(pose66, offsets):
    """World joint positions with the root translation at the origin (its own FK)."""
    rots, pos = [None] * 22, [None] * 22
    for j in range(22):
        local = rodrigues(pose66[3 * j:3 * j + 3])
        if PARENTS[j] < 0:
            rots[j], pos[j] = local, local @ offsets[j]
        else:
            rots[j] = rots[PARENTS[j]] @ local
            pos[j] = pos[PARENTS[j]] + rots[PARENTS[j]] @ offsets[j]
    return np.array(pos)


FEET = [7, 8, 10, 11]  # ankles and feet


def plant_feet(poses, trans, stance=None, clearance=0.02):
    """Puts the body on the floor the way a real performer stands on it.

    Height: the lowest joint (a foot) is `clearance` above the floor on every
    frame. Ground: the stance foot of each frame (`stance[f]`, a joint index;
    by default the lowest foot joint) does not slide, so the root travels as
    far as the legs carry it (the input's ground translation is ignored after
    frame 0): a walk's speed follows from its steps, and a squat's hips move
    back over planted feet.
    """
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "assets", "skeleton", "default.json")) as f:
        offsets = [np.array(j["offset"]) for j in json.load(f)["joints"]]
    rel = [joint_positions(poses[f, :66], offsets) for f in range(poses.shape[0])]
    for f in range(poses.shape[0]):
        trans[f, 2] = clearance - min(p[2] for p in rel[f])
        if f > 0:
            s = stance[f] if stance is not None else min(FEET, key=lambda j: rel[f][j][2])
            trans[f, :2] = trans[f - 1, :2] + rel[f - 1][s][:2] - rel[f][s][:2]


def frames(seconds):
    return int(round(seconds * FPS))


def base(n, heading=0.0):
    poses = np.zeros((n, 156))
    # Upright SMPL body (y up -> z up), facing world -y, then turned by `heading`.
    root = rot_z(heading) @ rot_x(math.pi / 2)
    poses[:, 0:3] = axis_angle(root)
    # Arms down from the T-pose, slightly bent.
    poses[:, 3 * J["l_shoulder"] + 2] = -1.25
    poses[:, 3 * J["r_shoulder"] + 2] = 1.25
    poses[:, 3 * J["l_elbow"] + 1] = -0.15
    poses[:, 3 * J["r_elbow"] + 1] = 0.15
    return poses


def walk():
    n = frames(4.0)
    poses = base(n)
    trans = np.zeros((n, 3))
    cadence = 1.8  # strides (left + right) per second
    stance = []
    for f in range(n):
        t = f / FPS
        ph = 2 * math.pi * cadence * t / 2
        swing = 0.45 * math.sin(ph)
        poses[f, 3 * J["l_hip"]] = -swing
        poses[f, 3 * J["r_hip"]] = swing
        poses[f, 3 * J["l_knee"]] = 0.1 + 0.55 * max(0.0, math.sin(ph + 1.2))
        poses[f, 3 * J["r_knee"]] = 0.1 + 0.55 * max(0.0, math.sin(ph + 1.2 + math.pi))
        poses[f, 3 * J["l_shoulder"]] = 0.3 * math.sin(ph)   # arms swing against the legs
        poses[f, 3 * J["r_shoulder"]] = -0.3 * math.sin(ph)
        poses[f, 3 * J["spine1"]] = 0.05
        # A leg stands while its thigh swings back: the left while cos(ph) < 0.
        stance.append(J["l_ankle"] if math.cos(ph) < 0 else J["r_ankle"])
        # Height and path follow from the legs (plant_feet).
    return poses, trans, stance


def squat():
    n = frames(4.0)
    poses = base(n)
    trans = np.zeros((n, 3))
    for f in range(n):
        t = f / FPS
        # Down over 1.5 s from 0.5 s, hold 0.5 s, up over 1.5 s.
        if t < 0.5:
            d = 0.0
        elif t < 2.0:
            d = 0.5 - 0.5 * math.cos(math.pi * (t - 0.5) / 1.5)
        elif t < 2.5:
            d = 1.0
        else:
            d = 0.5 + 0.5 * math.cos(math.pi * min(1.0, (t - 2.5) / 1.5))
        poses[f, 3 * J["l_hip"]] = poses[f, 3 * J["r_hip"]] = -1.4 * d
        poses[f, 3 * J["l_knee"]] = poses[f, 3 * J["r_knee"]] = 1.9 * d
        poses[f, 3 * J["l_ankle"]] = poses[f, 3 * J["r_ankle"]] = -0.45 * d
        poses[f, 3 * J["spine1"]] = 0.35 * d
        poses[f, 3 * J["l_shoulder"]] = poses[f, 3 * J["r_shoulder"]] = -0.9 * d  # arms forward for balance
        # Height and the hips' move back over the feet follow from the legs (plant_feet).
    return poses, trans, None


SAMPLES = [
    ("walk", walk, ["walk faster", "take bigger steps", "raise your left arm higher", "turn left"]),
    ("squat", squat, ["squat deeper", "do a shallower squat", "do it slower", "keep your arms still"]),
]


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "assets/samples"
    os.makedirs(out, exist_ok=True)
    index = []
    for name, make, instructions in SAMPLES:
        poses, trans, stance = make()
        plant_feet(poses, trans, stance)
        np.savez(os.path.join(out, name + ".npz"), poses=poses, trans=trans,
                 mocap_framerate=np.array(FPS), betas=np.zeros(16), gender=np.array("neutral"))
        index.append({"file": name + ".npz", "frames": int(poses.shape[0]), "fps": FPS,
                      "written_by": "scripts/make_samples.py (hand-written joint angles)",
                      "instructions": instructions, "probed_in": "assets/probes/cases.json"})
    with open(os.path.join(out, "samples.json"), "w") as f:
        json.dump({"samples": index}, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
