"""BVH import. Files of the SMPL 22-joint skeleton are read exactly, as
model/motion/bvh.h documents: joints named and nested as in JOINT_NAMES /
JOINT_PARENTS, rotation channels applied in the order listed, position
channels on the root only, degrees, metres, y-up; the world (z-up) maps to BVH
axes by C = RotX(-90 deg): root rotation = C^T R_bvh, translation = C^T
position - C^T ROOT OFFSET. Files of any other humanoid rig (Mixamo, CMU,
Unity Humanoid names, or a joint map) are retargeted onto our skeleton by
positions (_retarget.py). Pure functions; thread-safe."""

import json
import os

import numpy as np

from . import _retarget, _rotation
from ._bvh_channels import apply_channels
from ._skeleton import JOINT_NAMES, JOINT_PARENTS, NUM_JOINTS

_WORLD_TO_BVH = _rotation.axis_rotation("X", -np.pi / 2)
_CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
_SKELETON = os.path.join(os.path.dirname(os.path.abspath(__file__)), "default_skeleton.json")


class BvhError(ValueError):
    """A BVH file this reader cannot use; the message names the file and the problem."""


def default_offsets():
    """Our default skeleton's bone offsets (22 x 3, metres, body frame), as the server uses them."""
    with open(_SKELETON, encoding="utf-8") as f:
        joints = {j["name"]: j["offset"] for j in json.load(f)["joints"]}
    return np.array([joints[n] for n in JOINT_NAMES], np.float64)


class _Tokens:
    def __init__(self, text, source):
        self.words = text.split()
        self.pos = 0
        self.source = source

    def error(self, message):
        return BvhError(f"{self.source}: {message}")

    def next(self, what):
        if self.pos >= len(self.words):
            raise self.error(f"unexpected end of file, expected {what}")
        self.pos += 1
        return self.words[self.pos - 1]

    def expect(self, word):
        got = self.next(f"'{word}'")
        if got != word:
            raise self.error(f"expected '{word}', got '{got}'")

    def number(self, what):
        word = self.next(what)
        try:
            value = float(word)
        except ValueError:
            raise self.error(f"expected a number for {what}, got '{word}'") from None
        if not np.isfinite(value):
            raise self.error(f"{what} is not finite ('{word}')")
        return value


def _parse_hierarchy(t):
    """joints: [name, parent index, offset, channels] in file order; End Sites as "<parent>/End"."""
    t.expect("HIERARCHY")
    t.expect("ROOT")
    joints = []

    def parse_joint(parent):
        name = t.next("a joint name")
        if any(j[0] == name for j in joints):
            raise t.error(f"joint '{name}' appears twice")
        t.expect("{")
        t.expect("OFFSET")
        offset = np.array([t.number(f"the OFFSET of '{name}'") for _ in range(3)])
        channels = []
        index = len(joints)
        joints.append((name, parent, offset, channels))
        while True:
            word = t.next("CHANNELS, JOINT, End or '}'")
            if word == "CHANNELS":
                count = t.number(f"the channel count of '{name}'")
                if count != int(count) or not 0 <= count <= 6:
                    raise t.error(f"joint '{name}' has a bad channel count {count:g}")
                for _ in range(int(count)):
                    ch = t.next("a channel name")
                    if ch not in _CHANNELS:
                        raise t.error(f"joint '{name}' has an unknown channel '{ch}'")
                    channels.append(ch)
            elif word == "JOINT":
                parse_joint(index)
            elif word == "End":
                t.expect("Site")
                t.expect("{")
                t.expect("OFFSET")
                end = np.array([t.number("an End Site OFFSET") for _ in range(3)])
                t.expect("}")
                if all(j[0] != name + "/End" for j in joints):
                    joints.append((name + "/End", index, end, []))
            elif word == "}":
                break
            else:
                raise t.error(f"unexpected '{word}' in joint '{name}'")

    parse_joint(-1)
    return joints


def _read_values(t, joints):
    t.expect("MOTION")
    t.expect("Frames:")
    frames = t.number("the frame count")
    if frames != int(frames) or frames < 1:
        raise t.error(f"bad frame count {frames:g}")
    t.expect("Frame")
    t.expect("Time:")
    frame_time = t.number("the frame time")
    if frame_time <= 0:
        raise t.error(f"frame time must be > 0, got {frame_time:g}")
    frames = int(frames)
    per_frame = sum(len(j[3]) for j in joints)
    if per_frame == 0:
        raise t.error("the hierarchy has no CHANNELS (no motion data)")
    values = t.words[t.pos:]
    if len(values) != frames * per_frame:
        raise t.error(f"motion data has {len(values)} values, expected {frames} frames x {per_frame} channels"
                      f" = {frames * per_frame}")
    try:
        data = np.array(values, dtype=np.float64).reshape(frames, per_frame)
    except ValueError:
        raise t.error("motion data holds a value that is not a number") from None
    if not np.isfinite(data).all():
        raise t.error("motion data holds a value that is not finite")
    fps = 1.0 / frame_time
    if abs(fps - round(fps)) < 1e-7 * fps:
        fps = float(round(fps))
    return data, frames, fps


def _check_smpl(t, joints):
    seen = set()
    for name, parent, _, channels in joints:
        if name.endswith("/End"):
            continue
        index = JOINT_NAMES.index(name)
        want = JOINT_PARENTS[index]
        got = JOINT_NAMES.index(joints[parent][0]) if parent >= 0 else -1
        if got != want:
            expected = JOINT_NAMES[want] if want >= 0 else "none (the root)"
            raise t.error(f"joint '{name}' has the wrong parent (expected {expected})")
        if index != 0 and any(ch.endswith("position") for ch in channels):
            raise t.error(f"joint '{name}' has position channels; only the root may translate")
        seen.add(index)
    missing = [JOINT_NAMES[j] for j in range(NUM_JOINTS) if j not in seen]
    if missing:
        raise t.error(f"the hierarchy lacks joints: {', '.join(missing)}")


def _smpl_motion(joints, data, frames):
    c = _WORLD_TO_BVH
    root_offset = c.T @ joints[0][2]
    poses = np.zeros((frames, NUM_JOINTS, 3))
    trans = np.zeros((frames, 3))
    col = 0
    for name, _, offset, channels in joints:
        if name.endswith("/End"):
            continue
        index = JOINT_NAMES.index(name)
        pos, r, col = apply_channels(offset, channels, data, col)
        if index == 0:
            r = c.T @ r
            trans = pos @ c - root_offset  # c.T @ pos, row-wise
        poses[:, index] = _rotation.matrix_to_axis_angle(r)
    return poses.reshape(frames, 3 * NUM_JOINTS), trans


def parse_bvh(text, source="BVH", joint_map=None):
    """Parses BVH text; returns (poses N x 66 float64, trans N x 3, fps). Our
    skeleton is read exactly; another rig is retargeted (joint_map: a dict or
    JSON text {"<smpl joint>": "<rig joint>"}, a path to such a file, or None to
    recognise the names)."""
    t = _Tokens(text, source)
    joints = _parse_hierarchy(t)
    data, frames, fps = _read_values(t, joints)
    smpl_named = all(j[0].endswith("/End") or j[0] in JOINT_NAMES for j in joints)
    if smpl_named and joint_map is None:
        _check_smpl(t, joints)
        poses, trans = _smpl_motion(joints, data, frames)
        return poses, trans, fps
    try:
        mapping = None
        if isinstance(joint_map, (str, os.PathLike)) and not str(joint_map).lstrip().startswith("{"):
            try:
                with open(joint_map, encoding="utf-8") as f:
                    mapping = _retarget.parse_joint_map(f.read(), str(joint_map))
            except OSError as e:
                raise _retarget.RetargetError(f"joint map {joint_map}: cannot read: {e.strerror}") from None
        elif joint_map is not None:
            mapping = _retarget.parse_joint_map(joint_map, "joint map")
        poses, trans, _ = _retarget.retarget_bvh(joints, data, frames, default_offsets(), mapping)
    except _retarget.RetargetError as e:
        raise t.error(str(e)) from None
    return poses, trans, fps


def read_bvh(path, joint_map=None):
    """Reads a BVH file: (poses N x 66, trans N x 3, fps); see parse_bvh."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError as e:
        raise BvhError(f"{path}: cannot read: {e.strerror}") from None
    return parse_bvh(text, str(path), joint_map)


def _euler_zxy(r):
    """Angles (x, y, z) in radians of R = Rz(z) Rx(x) Ry(y), for (..., 3, 3)."""
    x = np.arcsin(np.clip(r[..., 2, 1], -1.0, 1.0))
    y = np.arctan2(-r[..., 2, 0], r[..., 2, 2])
    z = np.arctan2(-r[..., 0, 1], r[..., 1, 1])
    return x, y, z


def format_bvh(poses, trans, fps, offsets=None):
    """BVH text of a motion on our skeleton (poses N x 66, trans N x 3 z-up), as
    `motionedit convert` writes it (model/motion/bvh.h): SMPL joint names,
    metres, y-up, root `Xposition Yposition Zposition Zrotation Xrotation
    Yrotation`, others `Zrotation Xrotation Yrotation`, 6 decimals. offsets:
    the skeleton (22 x 3), default ours. Angles are not unwrapped across frames."""
    offsets = default_offsets() if offsets is None else np.asarray(offsets, np.float64)
    poses = np.asarray(poses, np.float64).reshape(len(poses), NUM_JOINTS, 3)
    trans = np.asarray(trans, np.float64).reshape(len(poses), 3)
    c = _WORLD_TO_BVH
    ends = {"head": (0.0, 0.12, 0.0), "left_foot": (0.0, 0.0, 0.06), "right_foot": (0.0, 0.0, 0.06)}
    order = []
    lines = ["HIERARCHY"]

    def joint(j, depth):
        ind = "\t" * depth
        order.append(j)
        offset = c @ offsets[0] if j == 0 else offsets[j]
        lines.append(f"{ind}{'ROOT' if j == 0 else 'JOINT'} {JOINT_NAMES[j]}")
        lines.append(f"{ind}{{")
        lines.append(f"{ind}\tOFFSET {offset[0]:.6f} {offset[1]:.6f} {offset[2]:.6f}")
        lines.append(f"{ind}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation" if j == 0
                     else f"{ind}\tCHANNELS 3 Zrotation Xrotation Yrotation")
        kids = [k for k in range(NUM_JOINTS) if JOINT_PARENTS[k] == j]
        for k in kids:
            joint(k, depth + 1)
        if not kids:
            name = JOINT_NAMES[j]
            o = offsets[j]
            end = ends.get(name, tuple(o * (0.09 / max(np.linalg.norm(o), 1e-9))))
            lines.extend([f"{ind}\tEnd Site", f"{ind}\t{{", f"{ind}\t\tOFFSET {end[0]:.6f} {end[1]:.6f} {end[2]:.6f}",
                          f"{ind}\t}}"])
        lines.append(f"{ind}}}")

    joint(0, 0)
    lines += ["MOTION", f"Frames: {len(poses)}", f"Frame Time: {1.0 / fps:.10f}"]
    r = _rotation.axis_angle_to_matrix(poses)
    r[:, 0] = c @ r[:, 0]
    x, y, z = (np.degrees(a) for a in _euler_zxy(r))
    root = (trans + offsets[0]) @ c.T
    for f in range(len(poses)):
        values = [*root[f]]
        for j in order:
            values += [z[f, j], x[f, j], y[f, j]]
        lines.append(" ".join(f"{v:.6f}" for v in values))
    return "\n".join(lines) + "\n"


def write_bvh(path, poses, trans, fps, offsets=None):
    """Writes format_bvh's text to `path` (through a temporary file and a rename)."""
    path = os.fspath(path)
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(format_bvh(poses, trans, fps, offsets))
    os.replace(tmp, path)
