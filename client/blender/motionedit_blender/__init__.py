"""motionedit for Blender: edit an SMPL armature's action from a text
instruction on a motionedit server (docs/blender.md).

    bpy.ops.motionedit.edit_action(instruction="raise your left arm higher",
                                   server="127.0.0.1:50051", sampler="dpmpp2m", steps=20, seed=0)

The armature needs SMPL joint names and parents, as Blender's BVH importer
builds them from `motionedit convert IN.npz OUT.bvh`. The add-on talks to the
server through the motionedit Python client (client/python)."""

bl_info = {
    "name": "motionedit",
    "author": "motionedit developers",
    "version": (0, 1, 0),
    "blender": (3, 0, 0),
    "location": "3D View > Sidebar > motionedit",
    "description": "Edit an SMPL armature's action from a text instruction on a motionedit server",
    "category": "Animation",
}

if "bpy" in locals():  # re-running the add-on's register in one session (F8 / reload)
    import importlib
    for _m in (rig, client_import, action_io, operator, panel, bvh_import_fix):  # noqa: F821
        importlib.reload(_m)

import bpy

from . import action_io, bvh_import_fix, client_import, operator, panel, rig



class MotionEditPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__
    client_path: bpy.props.StringProperty(
        name="Client path", subtype="DIR_PATH", default="",
        description="a folder holding the motionedit Python client package (a build's build/python); "
                    "empty: the installed one or MOTIONEDIT_PYTHONPATH")

    def draw(self, context):
        self.layout.prop(self, "client_path")


_classes = (MotionEditPreferences, panel.MotionEditSettings, operator.MOTIONEDIT_OT_edit_action, panel.MOTIONEDIT_PT_panel)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.motionedit = bpy.props.PointerProperty(type=panel.MotionEditSettings)
    bvh_import_fix.apply()


def unregister():
    bvh_import_fix.revert()
    del bpy.types.Scene.motionedit
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
