"""The motionedit sidebar panel (3D view, N panel, tab "motionedit") and its
scene settings. Main thread only, like all bpy UI."""

import bpy

from .operator import SAMPLERS


class MotionEditSettings(bpy.types.PropertyGroup):
    instruction: bpy.props.StringProperty(name="Instruction", default="raise your left arm higher")
    server: bpy.props.StringProperty(name="Server", default="127.0.0.1:50051")
    sampler: bpy.props.EnumProperty(name="Sampler", items=SAMPLERS, default="dpmpp2m")
    steps: bpy.props.IntProperty(name="Steps", default=20, min=0, max=1000)
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)
    changed: bpy.props.StringProperty(name="Changed", default="")  # the joints the last edit changed


class MOTIONEDIT_PT_panel(bpy.types.Panel):
    bl_label = "motionedit"
    bl_idname = "MOTIONEDIT_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "motionedit"

    def draw(self, context):
        s = context.scene.motionedit
        layout = self.layout
        layout.prop(s, "instruction", text="")
        layout.prop(s, "server")
        row = layout.row(align=True)
        row.prop(s, "sampler", text="")
        row.prop(s, "steps")
        layout.prop(s, "seed")
        op = layout.operator("motionedit.edit_action", text="Edit", icon="ARMATURE_DATA")
        op.instruction, op.server, op.sampler, op.steps, op.seed = s.instruction, s.server, s.sampler, s.steps, s.seed
        if s.changed:
            box = layout.box()
            box.label(text="Changed joints:")
            for item in s.changed.split(", "):
                box.label(text=item)
