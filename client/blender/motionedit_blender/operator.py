"""MOTIONEDIT_OT_edit_action: edits the active armature's action on a
motionedit server. An SMPL armature gets the result as a new action
`<action>_edit`, assigned to it (the source action is kept); another
humanoid rig (Mixamo, CMU, Unity names) is retargeted onto our skeleton and
the result comes back as a new SMPL armature `<armature>_edit` beside it. Runs on Blender's main
thread; progress goes to the window manager's progress indicator."""

import bpy

from . import action_io, rig
from .client_import import ClientMissing, load_client

SAMPLERS = [("dpmpp2m", "DPM-Solver++ (2M)", "fast: 20 steps"),
            ("ddim", "DDIM", "50 steps"),
            ("ddpm", "DDPM", "the paper's sampler: 300 steps, slow")]


class MOTIONEDIT_OT_edit_action(bpy.types.Operator):
    """Edit the active armature's action from a text instruction on a motionedit server"""

    bl_idname = "motionedit.edit_action"
    bl_label = "Edit Motion"
    bl_options = {"REGISTER", "UNDO"}

    instruction: bpy.props.StringProperty(name="Instruction", description="What to change, e.g. 'raise your left arm higher'")
    server: bpy.props.StringProperty(name="Server", default="127.0.0.1:50051", description="host:port of a motionedit server")
    sampler: bpy.props.EnumProperty(name="Sampler", items=SAMPLERS, default="dpmpp2m")
    steps: bpy.props.IntProperty(name="Steps", default=20, min=0, max=1000, description="0 = the sampler's default")
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0, description="0 = a random seed")
    token: bpy.props.StringProperty(name="Token", default="", description="bearer token, if the server asks for one",
                                    options={"HIDDEN", "SKIP_SAVE"})

    def execute(self, context):
        obj = context.active_object
        try:
            kind = action_io.check_armature(obj)
            if not self.instruction.strip():
                raise action_io.RigError("type an instruction, e.g. 'raise your left arm higher'")
            me = load_client()
        except (action_io.RigError, ClientMissing) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        scene = context.scene
        source_action = obj.animation_data.action
        try:
            if kind == "smpl":
                poses, trans, fps = action_io.read_action(scene, obj)
            else:
                poses, trans, fps = action_io.read_rig_action(scene, obj, kind)
        except action_io.RigError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, 1)
        try:
            with me.Client(self.server, token=self.token or None) as client:
                result = client.edit({"poses": poses, "trans": trans, "fps": fps}, self.instruction,
                                     sampler=self.sampler, steps=self.steps or None, seed=self.seed or None,
                                     on_progress=lambda step, total: wm.progress_update(step / max(total, 1)))
        except me.EditError as e:
            hint = " (is the server running at %s?)" % self.server if e.code in ("UNAVAILABLE", "DEADLINE_EXCEEDED") else ""
            self.report({"ERROR"}, "motionedit: %s: %s%s" % (e.code, e.details, hint))
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        start = int(round(source_action.frame_range[0]))
        if kind == "smpl":
            edited = action_io.write_action(obj, source_action.name + "_edit", result.poses, result.trans, start)
            obj.animation_data.action = edited
            where = edited.name
        else:  # another rig: the edit comes back on a new SMPL armature beside it
            try:
                target = action_io.new_smpl_armature(context, obj.name + "_edit", source_action.name + "_edit",
                                                     result.poses, result.trans, result.fps, start)
            except action_io.RigError as e:
                self.report({"ERROR"}, str(e))
                return {"CANCELLED"}
            edited = target.animation_data.action
            where = "%s on the new SMPL armature %s (the %s rig is kept)" % (edited.name, target.name, kind[0])
        edited["motionedit_instruction"] = self.instruction
        changed = rig.changed_joints(result.joint_change, me.JOINT_NAMES)
        settings = getattr(scene, "motionedit", None)
        if settings is not None:
            settings.changed = ", ".join("%s %.2f" % c for c in changed[:8]) or "(none predicted)"
        note = " — source far from the training data (%s), the edit may not follow" % \
            result.source_distance.worst_group if result.source_distance.far else ""
        self.report({"INFO"}, "motionedit: '%s' -> %s (%d frames)%s" % (self.instruction, where,
                                                                          result.num_frames, note))
        return {"FINISHED"}
