"""Reading an armature's action as an SMPL motion and writing an edited motion
as a new action (bpy). Functions run on Blender's main thread, like every bpy call."""

import os
import tempfile

import bpy
import numpy as np
from mathutils import Matrix

from . import rig
from .client_import import load_client


def smpl_joints():
    """The SMPL body joints' names and parents (the Python client's)."""
    me = load_client()
    return me.JOINT_NAMES, me.JOINT_PARENTS


class RigError(ValueError):
    """An armature or action the add-on cannot edit; the message says why."""


def check_armature(obj):
    """What kind of rig `obj` is: "smpl" for an armature with the SMPL body
    joints and parents (read exactly), or (scheme, joint map) for another
    humanoid rig whose names are recognised (Mixamo, CMU, Unity: retargeted).
    Raises RigError otherwise, or when it has no action."""
    if obj is None or obj.type != "ARMATURE":
        raise RigError("select an armature (the active object is %s)" % ("nothing" if obj is None else obj.type.lower()))
    if obj.animation_data is None or obj.animation_data.action is None:
        raise RigError("'%s' has no action to edit" % obj.name)
    bones = obj.data.bones
    joints, parents = smpl_joints()
    missing = [n for n in joints if n not in bones]
    if missing:
        try:
            return load_client().detect_joint_map([b.name for b in bones])
        except ValueError as e:
            raise RigError("'%s' is not an SMPL armature: it lacks the bones %s, and %s" % (
                obj.name, ", ".join(missing[:6]) + (" ..." if len(missing) > 6 else ""), e)) from None
    for j, name in enumerate(joints[1:], start=1):
        parent = bones[name].parent
        want = joints[parents[j]]
        if parent is None or parent.name != want:
            raise RigError("'%s' is not an SMPL armature: bone '%s' should be a child of '%s'" % (obj.name, name, want))
    return "smpl"


def rest_rotations(obj):
    return np.array([np.array(obj.data.bones[n].matrix_local.to_3x3()) for n in smpl_joints()[0]])


def read_action(scene, obj):
    """The active action of `obj` as (poses N x 66, trans N x 3, fps), one frame
    per scene frame over the action's range. Restores the current frame."""
    action = obj.animation_data.action
    start, end = (int(round(f)) for f in action.frame_range)
    fps = scene.render.fps / scene.render.fps_base
    rest = rest_rotations(obj)
    joints = smpl_joints()[0]
    pose = [obj.pose.bones[n] for n in joints]
    basis = np.empty((end - start + 1, len(joints), 3, 3))
    location = np.empty((end - start + 1, 3))
    current = scene.frame_current
    try:
        for i, frame in enumerate(range(start, end + 1)):
            scene.frame_set(frame)
            for j, pb in enumerate(pose):
                basis[i, j] = np.array(pb.matrix_basis.to_3x3())
            location[i] = np.array(pose[0].matrix_basis.to_translation())
    finally:
        scene.frame_set(current)
    local = rig.smpl_locals(rest, basis)
    poses = load_client().matrix_to_axis_angle(local).reshape(len(local), 3 * len(joints))
    return poses, rig.smpl_trans(rest[0], location), fps


def read_rig_action(scene, obj, kind):
    """Another humanoid rig's action (kind: (scheme, joint map) from
    check_armature) retargeted onto our skeleton by the bones' world positions
    (heads, plus the tips of leaf bones as "<bone>/End"): (poses, trans, fps)."""
    scheme, joint_map = kind
    me = load_client()
    action = obj.animation_data.action
    start, end = (int(round(f)) for f in action.frame_range)
    fps = scene.render.fps / scene.render.fps_base
    bones = list(obj.data.bones)
    names = [b.name for b in bones]
    parents = [names.index(b.parent.name) if b.parent else -1 for b in bones]
    leaves = [i for i, b in enumerate(bones) if not b.children]
    names += [names[i] + "/End" for i in leaves]
    parents += leaves
    mw = obj.matrix_world
    rest = np.array([list(mw @ b.head_local) for b in bones] + [list(mw @ bones[i].tail_local) for i in leaves])
    pose = [obj.pose.bones[b.name] for b in bones]
    positions = np.empty((end - start + 1, len(names), 3))
    current = scene.frame_current
    try:
        for f, frame in enumerate(range(start, end + 1)):
            scene.frame_set(frame)
            positions[f, :len(bones)] = [list(mw @ pb.head) for pb in pose]
            positions[f, len(bones):] = [list(mw @ pose[i].tail) for i in leaves]
    finally:
        scene.frame_set(current)
    try:
        poses, trans, _ = me.retarget_positions(names, parents, rest, positions, me.default_offsets(), joint_map, scheme)
    except ValueError as e:
        raise RigError("'%s': %s" % (obj.name, e)) from None
    return poses, trans, fps


def new_smpl_armature(context, name, action_name, poses, trans, fps, start_frame):
    """A new SMPL armature `name` holding the motion as action `action_name`, as
    Blender's BVH importer builds it from our export; returns the object."""
    me = load_client()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, name + ".bvh")
        me.write_bvh(path, poses, trans, fps)
        result = bpy.ops.import_anim.bvh(filepath=path, global_scale=1.0, frame_start=start_frame,
                                         update_scene_fps=False, update_scene_duration=False)
    if result != {"FINISHED"}:
        raise RigError("Blender's BVH importer could not build the edited armature")
    obj = context.view_layer.objects.active
    obj.name = name
    obj.animation_data.action.name = action_name
    return obj


def _set_curve(action, group, path, index, frames, values):
    fc = action.fcurves.new(data_path=path, index=index, action_group=group)
    fc.keyframe_points.add(len(frames))
    co = np.empty(2 * len(frames))
    co[0::2], co[1::2] = frames, values
    fc.keyframe_points.foreach_set("co", co.tolist())
    for kp in fc.keyframe_points:
        kp.interpolation = "LINEAR"
    fc.update()


def write_action(obj, name, poses, trans, start_frame):
    """A new action `name` on the SMPL armature `obj` holding the motion (poses
    N x 66, trans N x 3), keyed at every frame from start_frame, in each bone's
    rotation mode; returns it (not yet assigned)."""
    rest = rest_rotations(obj)
    joints = smpl_joints()[0]
    local = load_client().axis_angle_to_matrix(np.asarray(poses).reshape(len(poses), len(joints), 3))
    basis = rig.bone_bases(rest, local)
    location = rig.root_location(rest[0], trans)
    action = bpy.data.actions.new(name)
    frames = np.arange(len(poses), dtype=np.float64) + start_frame
    for j, bone in enumerate(joints):
        pb = obj.pose.bones[bone]
        prefix = 'pose.bones["%s"].' % bone
        mode = pb.rotation_mode
        mats = [Matrix(b.tolist()) for b in basis[:, j]]
        if mode == "QUATERNION":
            values, prev = [], None
            for m in mats:
                q = m.to_quaternion()
                if prev is not None and q.dot(prev) < 0:
                    q.negate()  # the short way from the previous key
                values.append(tuple(q))
                prev = q
            path, width = "rotation_quaternion", 4
        elif mode == "AXIS_ANGLE":
            values = []
            for m in mats:
                axis, angle = m.to_quaternion().to_axis_angle()
                values.append((angle, *axis))
            path, width = "rotation_axis_angle", 4
        else:
            values, prev = [], None
            for m in mats:
                e = m.to_euler(mode, prev) if prev is not None else m.to_euler(mode)
                values.append(tuple(e))
                prev = e
            path, width = "rotation_euler", 3
        values = np.array(values)
        for k in range(width):
            _set_curve(action, bone, prefix + path, k, frames, values[:, k])
        if j == 0:
            for k in range(3):
                _set_curve(action, bone, prefix + "location", k, frames, location[:, k])
    return action
