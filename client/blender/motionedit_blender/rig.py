"""Armature motion <-> SMPL motion, without bpy (numpy only), so it is testable
and reusable. The armature is one with SMPL joint names whose rest pose is the
SMPL T-pose, as Blender's BVH importer builds it from our BVH export
(model/motion/bvh.h) with its default axes (BVH y-up -> Blender z-up, the map
A = RotX(+90 deg)); bones may point any way in their rest frames.

Derivation (docs/blender.md): the BVH writes the root as C * R_root with
C = RotX(-90 deg) and the other joints' local rotations R_j unchanged; Blender
turns a BVH global rotation G into A G A^-1 and keeps each bone's rest matrix
`rest_j` (armature space). With `basis_j` the pose bone's rotation relative to
its rest (matrix_basis), that gives
    R_j    = A^-1 rest_j basis_j rest_j^-1 A     (j > 0),
    R_root = rest_0 basis_0 rest_0^-1 A,
and, because A C = I, the armature's space is the SMPL world (z up): the
translation is the pelvis head's offset from its rest position,
trans = rest_0 location_0. Pure functions; thread-safe."""

import numpy as np

A = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # RotX(+90 deg)


def smpl_locals(rest, basis):
    """rest (22, 3, 3) bones' rest rotations in armature space; basis (N, 22, 3, 3)
    pose-bone rotations relative to rest. Returns the SMPL local rotations (N, 22, 3, 3)."""
    rest = np.asarray(rest, np.float64)
    basis = np.asarray(basis, np.float64)
    rest_t = np.swapaxes(rest, -1, -2)
    world_like = rest[None] @ basis @ rest_t[None]  # each bone's rotation away from rest, armature axes
    out = A.T @ world_like @ A
    out[:, 0] = world_like[:, 0] @ A
    return out


def bone_bases(rest, local):
    """The inverse of smpl_locals: SMPL local rotations (N, 22, 3, 3) -> pose-bone bases."""
    rest = np.asarray(rest, np.float64)
    local = np.asarray(local, np.float64)
    rest_t = np.swapaxes(rest, -1, -2)
    world_like = A @ local @ A.T
    world_like[:, 0] = local[:, 0] @ A.T
    return rest_t[None] @ world_like @ rest[None]


def smpl_trans(root_rest, root_location):
    """The root translation (N, 3) from the pelvis bone's location channels (N, 3)."""
    return np.asarray(root_location, np.float64) @ np.asarray(root_rest, np.float64).T


def root_location(root_rest, trans):
    """The pelvis bone's location channels (N, 3) that put the root at `trans` (N, 3)."""
    return np.asarray(trans, np.float64) @ np.asarray(root_rest, np.float64)


def changed_joints(joint_change, names, share=0.1):
    """The joints an edit changed, most first: (name, value) for the body joints
    1..21 whose predicted change is > 0 and >= `share` of the largest (as the CLI prints)."""
    values = list(joint_change)
    top = max(values, default=0.0)
    picked = [(names[i + 1], float(v)) for i, v in enumerate(values) if v > 0 and v >= share * top]
    return sorted(picked, key=lambda p: -p[1])
