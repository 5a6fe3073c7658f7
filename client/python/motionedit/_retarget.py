"""Motion of any humanoid rig onto the SMPL skeleton, by joint positions: the
Python twin of model/motion/retarget.h (docs/formats.md "BVH from any rig"),
for BVH files and Blender armatures whose joints are not SMPL-named.

retarget_positions() takes a rig's joint names, parents, rest positions and
per-frame positions in our world axes (z up); rig_from_bvh() gives those for
a BVH file. Names of Mixamo, CMU and Unity Humanoid rigs are recognised, or a
joint map {"<smpl joint>": "<rig joint>"} is given. Pure functions; thread-safe."""

import json

import numpy as np

from . import _rotation
from ._bvh_channels import apply_channels
from ._skeleton import JOINT_NAMES, JOINT_PARENTS, NUM_JOINTS

_MIXAMO = ("Hips", "LeftUpLeg", "RightUpLeg", "", "LeftLeg", "RightLeg", "", "LeftFoot", "RightFoot", "",
           "LeftToeBase", "RightToeBase", "Neck", "LeftShoulder", "RightShoulder", "Head", "LeftArm", "RightArm",
           "LeftForeArm", "RightForeArm", "LeftHand", "RightHand")
_UNITY = ("Hips", "UpperLeg_L", "UpperLeg_R", "", "LowerLeg_L", "LowerLeg_R", "", "Foot_L", "Foot_R", "",
          "Toes_L", "Toes_R", "Neck", "Shoulder_L", "Shoulder_R", "Head", "UpperArm_L", "UpperArm_R",
          "LowerArm_L", "LowerArm_R", "Hand_L", "Hand_R")
PELVIS, LHIP, RHIP, SPINE1, LKNEE, SPINE2, LANKLE, SPINE3 = 0, 1, 2, 3, 4, 6, 7, 9
LFOOT, RFOOT, NECK, LCOLLAR, RCOLLAR, HEAD, LSHOULDER, RSHOULDER = 10, 11, 12, 13, 14, 15, 16, 17
_DERIVABLE = (SPINE1, SPINE2, SPINE3, LFOOT, RFOOT)
_HINGES = {LHIP: (1.0, 0.0, 0.0), RHIP: (1.0, 0.0, 0.0), LSHOULDER: (0.0, -1.0, 0.0), RSHOULDER: (0.0, 1.0, 0.0)}
_WORLD_TO_BVH = _rotation.axis_rotation("X", -np.pi / 2)


class RetargetError(ValueError):
    """A rig that cannot be retargeted; the message says why."""


def _bare(name):
    return name.rsplit(":", 1)[-1].lower()


def _match(names, scheme_names):
    bare = {_bare(n): n for n in names}
    joint_map, missing = {}, []
    for j, want in enumerate(scheme_names):
        if not want:
            continue
        if want.lower() in bare:
            joint_map[JOINT_NAMES[j]] = bare[want.lower()]
        elif j not in _DERIVABLE:
            missing.append(want)
    return joint_map, missing


def detect_joint_map(names):
    """(scheme, joint map) for rig joint names in a known scheme; RetargetError otherwise."""
    names = [n for n in names if not n.endswith("/End")]
    found, miss_m = _match(names, _MIXAMO)
    if not miss_m:
        bare = {_bare(n) for n in names}
        return ("cmu" if "lowerback" in bare or "lhipjoint" in bare else "mixamo"), found
    found_u, miss_u = _match(names, _UNITY)
    if not miss_u:
        return "unity", found_u
    closest, missing = ("Mixamo/CMU", miss_m) if len(miss_m) <= len(miss_u) else ("Unity", miss_u)
    raise RetargetError(f"the rig's joint names follow no known scheme (Mixamo/CMU, Unity Humanoid, SMPL); closest: "
                        f"{closest}, which lacks {', '.join(missing)}; give a joint map (docs/formats.md)")


def parse_joint_map(text, source="joint map"):
    """A JSON joint map {"<smpl joint>": "<rig joint>"}; every joint but spine1..3 and the feet is required."""
    try:
        data = json.loads(text) if isinstance(text, str) else dict(text)
    except (ValueError, TypeError):
        raise RetargetError(f"{source}: not a JSON object {{\"<smpl joint>\": \"<rig joint>\"}}") from None
    if not isinstance(data, dict):
        raise RetargetError(f"{source}: not a JSON object {{\"<smpl joint>\": \"<rig joint>\"}}")
    for key, value in data.items():
        if key not in JOINT_NAMES:
            raise RetargetError(f"{source}: unknown joint name '{key}' (expected SMPL body joints)")
        if not isinstance(value, str) or not value:
            raise RetargetError(f"{source}: '{key}' must name a rig joint (a non-empty string)")
    for j, name in enumerate(JOINT_NAMES):
        if name not in data and j not in _DERIVABLE:
            raise RetargetError(f"{source}: no rig joint for '{name}' (only spine1..3 and the feet may be left out)")
    return dict(data)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-12)


def _frame(up, left):
    """Frames (..., 3, 3) with columns (left, up, left x up), `up` exact."""
    u = _unit(up)
    l = _unit(left - u * np.sum(left * u, -1, keepdims=True))
    return np.stack([l, u, np.cross(l, u)], axis=-1)


def _between(a, b):
    """Smallest rotations (N, 3, 3) taking unit directions a onto b (N, 3)."""
    axis = np.cross(a, b)
    s = np.linalg.norm(axis, axis=-1)
    c = np.sum(a * b, -1)
    angle = np.arctan2(s, c)
    v = np.where((s > 1e-9)[:, None], axis * (angle / np.maximum(s, 1e-300))[:, None], 0.0)
    flip = (s <= 1e-9) & (c < 0)
    if flip.any():  # 180 degrees about a perpendicular
        perp = np.where((np.abs(a[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        perp = _unit(perp - a * np.sum(perp * a, -1, keepdims=True))
        v[flip] = perp[flip] * np.pi
    return _rotation.axis_angle_to_matrix(v)


def _along(points, t):
    """Points at fraction t of each frame's polyline length: points (N, K, 3)."""
    seg = np.linalg.norm(np.diff(points, axis=1), axis=-1)  # N, K-1
    if seg.shape[1] == 0:
        return points[:, 0]
    cum = np.concatenate([np.zeros((len(points), 1)), np.cumsum(seg, 1)], 1)
    want = t * cum[:, -1]
    out = np.empty((len(points), 3))
    for f in range(len(points)):
        i = int(np.clip(np.searchsorted(cum[f], want[f]), 1, seg.shape[1]))
        frac = 0.0 if seg[f, i - 1] < 1e-12 else min(1.0, (want[f] - cum[f, i - 1]) / seg[f, i - 1])
        out[f] = points[f, i - 1] + (points[f, i] - points[f, i - 1]) * frac
    return out


def _height(p, spine):
    h = (np.linalg.norm(p[..., LHIP, :] - p[..., LKNEE, :], axis=-1) + np.linalg.norm(p[..., LKNEE, :] - p[..., LANKLE, :], axis=-1)
         + np.linalg.norm(p[..., NECK, :] - p[..., HEAD, :], axis=-1))
    return h + np.linalg.norm(np.diff(spine, axis=-2), axis=-1).sum(-1)


def retarget_positions(names, parents, rest, positions, offsets, joint_map=None, scheme="file"):
    """Our motion from a rig's joint positions.

    names, parents: the rig's joints (parent index, -1 for a root); rest (J, 3)
    rest positions in any axes (only lengths are used); positions (N, J, 3)
    per frame in our world axes (z up), the rig's units; offsets (22, 3) our
    skeleton's bone offsets (body frame, metres). joint_map: {"<smpl>": "<rig>"}
    or None to recognise the names. Returns (poses N x 66, trans N x 3, report
    {"scheme", "units", "scale"})."""
    names = list(names)
    if joint_map is None:
        scheme, joint_map = detect_joint_map(names)
    index = {n: i for i, n in enumerate(names)}
    idx = [-1] * NUM_JOINTS
    for j, smpl in enumerate(JOINT_NAMES):
        rig_name = joint_map.get(smpl, "")
        if rig_name:
            if rig_name not in index:
                raise RetargetError(f"joint map ({scheme}): '{rig_name}' (for {smpl}) is not a joint of the rig")
            idx[j] = index[rig_name]
        elif j not in _DERIVABLE:
            raise RetargetError(f"joint map ({scheme}): no rig joint for '{smpl}'")
    for foot in (LFOOT, RFOOT):
        if idx[foot] < 0:
            ankle = idx[JOINT_PARENTS[foot]]
            kids = [k for k, p in enumerate(parents) if p == ankle]
            if not kids:
                raise RetargetError(f"joint map ({scheme}): no joint below '{names[ankle]}' to stand for {JOINT_NAMES[foot]}")
            idx[foot] = kids[0]
    spine = []
    k = idx[NECK]
    while k >= 0:
        spine.append(k)
        if k == idx[PELVIS]:
            break
        k = parents[k]
    if spine[-1] != idx[PELVIS]:
        raise RetargetError(f"the rig's neck '{names[idx[NECK]]}' does not hang below its pelvis '{names[idx[PELVIS]]}'")
    spine.reverse()

    offsets = np.asarray(offsets, np.float64)
    ours = np.zeros((NUM_JOINTS, 3))
    for j in range(1, NUM_JOINTS):
        ours[j] = ours[JOINT_PARENTS[j]] + offsets[j]
    cum = np.cumsum([np.linalg.norm(offsets[j]) for j in (SPINE1, SPINE2, SPINE3, NECK)])
    spine_t = cum[:3] / cum[3]
    our_height = float(_height(ours, ours[[PELVIS, SPINE1, SPINE2, SPINE3, NECK]]))

    def smpl_positions(p):  # p (N, J, 3) -> (N, 22, 3)
        out = np.zeros((len(p), NUM_JOINTS, 3))
        for j in range(NUM_JOINTS):
            if idx[j] >= 0:
                out[:, j] = p[:, idx[j]]
        line = p[:, spine]
        for j, t in zip((SPINE1, SPINE2, SPINE3), spine_t):
            if idx[j] < 0:
                out[:, j] = _along(line, t)
        return out

    rest = np.asarray(rest, np.float64)[None]
    rig_height = float(_height(smpl_positions(rest)[0], rest[0, spine]))
    ratio = rig_height / our_height
    if 0.4 < ratio < 2.5:
        units = "m"
    elif 40 < ratio < 250:
        units = "cm"
    else:
        raise RetargetError(f"cannot tell the rig's units: its legs, spine and neck measure {rig_height:g} units "
                            f"against our {our_height:.2f} m (expected metres or centimetres)")
    scale = our_height / rig_height
    p = smpl_positions(np.asarray(positions, np.float64) * scale)
    n = len(p)
    pelvis_rest = _frame(offsets[SPINE1], offsets[LHIP] - offsets[RHIP])
    chest_rest = _frame(offsets[NECK], offsets[LCOLLAR] - offsets[RCOLLAR])
    children = [[c for c in range(NUM_JOINTS) if JOINT_PARENTS[c] == j] for j in range(NUM_JOINTS)]
    world = np.zeros((n, NUM_JOINTS, 3, 3))
    local = np.zeros((n, NUM_JOINTS, 3, 3))
    for j in range(NUM_JOINTS):
        parent = JOINT_PARENTS[j]
        base = np.broadcast_to(np.eye(3), (n, 3, 3)) if parent < 0 else world[:, parent]
        if j == PELVIS:
            world[:, j] = _frame(p[:, SPINE1] - p[:, PELVIS], p[:, LHIP] - p[:, RHIP]) @ pelvis_rest.T
        elif j == SPINE3:
            world[:, j] = _frame(p[:, NECK] - p[:, SPINE3], p[:, LCOLLAR] - p[:, RCOLLAR]) @ chest_rest.T
        elif len(children[j]) == 1:
            c = children[j][0]
            d = _unit(p[:, c] - p[:, j])
            w = _between(_unit(base @ offsets[c]), d) @ base
            if j in _HINGES:
                lower = _unit(p[:, children[c][0]] - p[:, c])
                bend = np.cross(d, lower)
                s = np.linalg.norm(bend, axis=-1)
                weight = np.clip((s - 0.1) / 0.2, 0.0, 1.0)
                h = w @ np.array(_HINGES[j])
                nrm = _unit(bend)
                angle = np.arctan2(np.sum(np.cross(h, nrm) * d, -1), np.sum(h * nrm, -1))
                w = _rotation.axis_angle_to_matrix(d * (weight * angle)[:, None]) @ w
            world[:, j] = w
        else:
            world[:, j] = base
        local[:, j] = world[:, j] if parent < 0 else np.swapaxes(base, -1, -2) @ world[:, j]
    poses = _rotation.matrix_to_axis_angle(local).reshape(n, 3 * NUM_JOINTS)
    trans = p[:, PELVIS] - offsets[0]
    if not (np.isfinite(poses).all() and np.isfinite(trans).all()):
        raise RetargetError("the rig's motion gives values that are not finite")
    return poses, trans, {"scheme": scheme, "units": units, "scale": scale}


def rig_world_positions(joints, values, frames):
    """Forward kinematics of a parsed BVH rig: (N, J, 3) in the file's axes."""
    n, nj = frames, len(joints)
    data = np.asarray(values, np.float64).reshape(n, -1)
    pos = np.zeros((n, nj, 3))
    rot = np.zeros((n, nj, 3, 3))
    col = 0
    for k, (name, parent, offset, channels) in enumerate(joints):
        local, r, col = apply_channels(offset, channels, data, col)
        if parent < 0:
            rot[:, k], pos[:, k] = r, local
        else:
            rot[:, k] = rot[:, parent] @ r
            pos[:, k] = pos[:, parent] + np.einsum("nij,nj->ni", rot[:, parent], local)
    return pos


def retarget_bvh(joints, values, frames, offsets, joint_map=None):
    """A parsed BVH rig (joints: (name, parent, offset, channels) in file order,
    End Sites named "<parent>/End" without channels) onto our skeleton."""
    names = [j[0] for j in joints]
    parents = [j[1] for j in joints]
    rest = np.zeros((len(joints), 3))
    for k, (_, parent, offset, _) in enumerate(joints):
        rest[k] = offset if parent < 0 else rest[parent] + np.asarray(offset)
    world = rig_world_positions(joints, values, frames) @ _WORLD_TO_BVH  # rows: C^T p
    scheme = "file"
    if joint_map is None:
        scheme, joint_map = detect_joint_map(names)
    return retarget_positions(names, parents, rest, world, offsets, joint_map, scheme)
