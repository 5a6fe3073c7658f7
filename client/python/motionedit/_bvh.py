"""BVH import for the SMPL 22-joint skeleton, as model/motion/bvh.h documents it:
joints named and nested as in JOINT_NAMES / JOINT_PARENTS (End Sites ignored),
each joint's rotation channels applied in the order listed, position channels on
the root only, degrees, metres, y-up. The world (z-up) maps to BVH axes by
C = RotX(-90 deg): root rotation = C^T * R_bvh, translation = C^T * position -
C^T * ROOT OFFSET. Pure functions; thread-safe."""

import numpy as np

from . import _rotation
from ._skeleton import JOINT_NAMES, JOINT_PARENTS, NUM_JOINTS

_WORLD_TO_BVH = _rotation.axis_rotation("X", -np.pi / 2)
_CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


class BvhError(ValueError):
    """A BVH file this reader cannot use; the message names the file and the problem."""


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


def parse_bvh(text, source="BVH"):
    """Parses BVH text; returns (poses N x 66 float64, trans N x 3, fps)."""
    t = _Tokens(text, source)
    t.expect("HIERARCHY")
    joints = []  # (smpl index, offset, channels), in file order

    def parse_joint(parent):
        name = t.next("a joint name")
        if name not in JOINT_NAMES:
            raise t.error(f"joint '{name}' is not an SMPL body joint (expected one of {', '.join(JOINT_NAMES)})")
        index = JOINT_NAMES.index(name)
        if any(j[0] == index for j in joints):
            raise t.error(f"joint '{name}' appears twice")
        if JOINT_PARENTS[index] != parent:
            want = JOINT_NAMES[JOINT_PARENTS[index]] if JOINT_PARENTS[index] >= 0 else "none (the root)"
            raise t.error(f"joint '{name}' has the wrong parent (expected {want})")
        t.expect("{")
        t.expect("OFFSET")
        offset = np.array([t.number(f"the OFFSET of '{name}'") for _ in range(3)])
        channels = []  # filled below; the entry goes in now, in file (depth-first) order
        joints.append((index, offset, channels))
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
                    if ch.endswith("position") and index != 0:
                        raise t.error(f"joint '{name}' has position channels; only the root may translate")
                    channels.append(ch)
            elif word == "JOINT":
                parse_joint(index)
            elif word == "End":
                t.expect("Site")
                t.expect("{")
                t.expect("OFFSET")
                for _ in range(3):
                    t.number("an End Site OFFSET")
                t.expect("}")
            elif word == "}":
                break
            else:
                raise t.error(f"unexpected '{word}' in joint '{name}'")

    t.expect("ROOT")
    parse_joint(-1)
    missing = [JOINT_NAMES[j] for j in range(NUM_JOINTS) if all(d[0] != j for d in joints)]
    if missing:
        raise t.error(f"the hierarchy lacks joints: {', '.join(missing)}")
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
    return _read_frames(t, joints, int(frames), frame_time)


def _read_frames(t, joints, frames, frame_time):
    per_frame = sum(len(j[2]) for j in joints)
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
    c = _WORLD_TO_BVH
    root_offset = c.T @ next(j[1] for j in joints if j[0] == 0)
    poses = np.zeros((frames, NUM_JOINTS, 3))
    trans = np.zeros((frames, 3))
    col = 0
    for index, offset, channels in joints:
        r = np.broadcast_to(np.eye(3), (frames, 3, 3)).copy()
        pos = np.broadcast_to(offset, (frames, 3)).copy()
        for ch in channels:
            v = data[:, col]
            col += 1
            axis = ch[0]
            if ch.endswith("position"):
                pos[:, "XYZ".index(axis)] = v
            else:
                r = r @ _rotation.axis_rotation(axis, np.radians(v))
        if index == 0:
            r = c.T @ r
            trans = pos @ c - root_offset  # c.T @ pos, row-wise
        poses[:, index] = _rotation.matrix_to_axis_angle(r)
    fps = 1.0 / frame_time
    if abs(fps - round(fps)) < 1e-7 * fps:
        fps = float(round(fps))
    return poses.reshape(frames, 3 * NUM_JOINTS), trans, fps


def read_bvh(path):
    """Reads a BVH file of the SMPL skeleton: (poses N x 66, trans N x 3, fps)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError as e:
        raise BvhError(f"{path}: cannot read: {e.strerror}") from None
    return parse_bvh(text, str(path))
