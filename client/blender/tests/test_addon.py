"""The Blender add-on in headless Blender against a real motionedit-server with
the bundled model (ctest BlenderAddon):
  blender -b --factory-startup --python-exit-code 1 --python test_addon.py
Environment as client/python/tests/test_client.py, plus PYTHONPATH-like
MOTIONEDIT_PYTHONPATH for the client. Exits non-zero when a test fails."""

import os
import subprocess
import sys
import tempfile
import unittest

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))                         # the add-on
sys.path.insert(0, os.path.join(HERE, "..", "..", "python", "tests"))  # the server helper
import motionedit_blender  # noqa: E402
from motionedit_blender import action_io  # noqa: E402
from motionedit_blender.client_import import load_client  # noqa: E402

me = load_client()  # the Python client, as the add-on finds it (before the helper imports it)
from test_client import CLI, SAMPLES, Server, as_mixamo_cm  # noqa: E402


def rotation_gap(a, b):
    """Largest entry-wise gap between the rotation matrices of two N x 66 pose arrays."""
    ma = me.axis_angle_to_matrix(np.asarray(a).reshape(-1, 22, 3))
    mb = me.axis_angle_to_matrix(np.asarray(b).reshape(-1, 22, 3))
    return float(np.abs(ma - mb).max())


class AddonTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        motionedit_blender.register()
        cls.server = Server()
        cls.tmp = tempfile.TemporaryDirectory()
        walk = np.load(os.path.join(SAMPLES, "walk.npz"))
        cls.walk = {"poses": walk["poses"][:90, :66], "trans": walk["trans"][:90], "mocap_framerate": 60.0}
        npz = os.path.join(cls.tmp.name, "walk.npz")
        np.savez(npz, **cls.walk)
        cls.bvh = os.path.join(cls.tmp.name, "walk.bvh")
        done = subprocess.run([CLI, "convert", npz, cls.bvh], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        motionedit_blender.unregister()
        cls.tmp.cleanup()

    def import_walk(self):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        # Blender's own importer (its 'rU' bug worked around while the add-on is on).
        self.assertEqual(bpy.ops.import_anim.bvh(filepath=self.bvh, global_scale=1.0, update_scene_fps=True,
                                                 update_scene_duration=True), {"FINISHED"})
        obj = bpy.context.active_object
        self.assertEqual(obj.type, "ARMATURE")
        return obj

    def test_reads_the_imported_action_as_the_source(self):
        obj = self.import_walk()
        poses, trans, fps = action_io.read_action(bpy.context.scene, obj)
        self.assertEqual(fps, 60.0)
        self.assertEqual(poses.shape, (90, 66))
        self.assertLess(rotation_gap(poses, self.walk["poses"]), 1e-4)
        np.testing.assert_allclose(trans, self.walk["trans"], atol=1e-4)

    def test_edit_adds_an_assigned_action_holding_the_servers_result(self):
        obj = self.import_walk()
        source_name = obj.animation_data.action.name
        for mode in ("NATIVE", "QUATERNION"):
            with self.subTest(rotation_mode=mode):
                if mode == "QUATERNION":
                    obj.animation_data.action = bpy.data.actions[source_name]
                    for pb in obj.pose.bones:
                        pb.rotation_mode = "QUATERNION"
                    # Re-key the source in quaternions (the euler curves no longer drive the bones).
                    quat = action_io.write_action(obj, source_name + "_q", self.walk["poses"], self.walk["trans"], 1)
                    obj.animation_data.action = quat
                    poses, trans, _ = action_io.read_action(bpy.context.scene, obj)
                    self.assertLess(rotation_gap(poses, self.walk["poses"]), 1e-4)
                    np.testing.assert_allclose(trans, self.walk["trans"], atol=1e-4)
                start = obj.animation_data.action.name
                got = bpy.ops.motionedit.edit_action(instruction="raise your left arm higher",
                                                     server=self.server.address, sampler="dpmpp2m", steps=4, seed=5)
                self.assertEqual(got, {"FINISHED"})
                edited = obj.animation_data.action
                self.assertEqual(edited.name, start + "_edit")
                self.assertIn(start, bpy.data.actions)  # the source is kept
                self.assertEqual(tuple(edited.frame_range), (1.0, 90.0))
                # The action holds what the server returns for the same source and seed.
                with me.Client(self.server.address) as client:
                    want = client.edit(dict(self.walk), "raise your left arm higher", sampler="dpmpp2m", steps=4,
                                       seed=5)
                poses, trans, _ = action_io.read_action(bpy.context.scene, obj)
                self.assertLess(rotation_gap(poses, want.poses), 1e-3)
                np.testing.assert_allclose(trans, want.trans, atol=1e-3)
                self.assertTrue(bpy.context.scene.motionedit.changed)
                self.assertNotEqual(bpy.context.scene.motionedit.changed, "(none predicted)")

    def test_another_rig_is_retargeted_and_the_edit_is_a_new_smpl_armature(self):
        with open(self.bvh) as f:
            mixamo = os.path.join(self.tmp.name, "mixamo_walk.bvh")
            with open(mixamo, "w") as out:
                out.write(as_mixamo_cm(f.read()))
        bpy.ops.wm.read_factory_settings(use_empty=True)
        self.assertEqual(bpy.ops.import_anim.bvh(filepath=mixamo, global_scale=1.0, update_scene_fps=True,
                                                 update_scene_duration=True), {"FINISHED"})
        rig = bpy.context.active_object
        self.assertIn("mixamorig:Hips", rig.data.bones)
        got = bpy.ops.motionedit.edit_action(instruction="raise your left arm higher", server=self.server.address,
                                             sampler="dpmpp2m", steps=4, seed=9)
        self.assertEqual(got, {"FINISHED"})
        self.assertIn("mixamo_walk", bpy.data.objects)  # the rig is kept
        edited = bpy.data.objects["mixamo_walk_edit"]
        self.assertIn("pelvis", edited.data.bones)
        self.assertEqual(edited.animation_data.action.name, "mixamo_walk_edit")
        # The new armature plays what the server returns for the rig's BVH retargeted by the client.
        with me.Client(self.server.address) as client:
            want = client.edit(mixamo, "raise your left arm higher", sampler="dpmpp2m", steps=4, seed=9)
        poses, trans, _ = action_io.read_action(bpy.context.scene, edited)
        self.assertEqual(poses.shape, (90, 66))
        self.assertLess(rotation_gap(poses, want.poses), 1e-3)
        np.testing.assert_allclose(trans, want.trans, atol=1e-3)

    def test_errors_are_reports(self):
        obj = self.import_walk()
        with self.assertRaisesRegex(RuntimeError, "type an instruction"):
            bpy.ops.motionedit.edit_action(instruction=" ", server=self.server.address)
        with self.assertRaisesRegex(RuntimeError, "UNAVAILABLE.*is the server running at 127.0.0.1:1"):
            bpy.ops.motionedit.edit_action(instruction="walk", server="127.0.0.1:1")
        with self.assertRaisesRegex(RuntimeError, "INVALID_ARGUMENT"):
            bpy.ops.motionedit.edit_action(instruction="walk", server=self.server.address, sampler="ddpm", steps=1000)
        self.assertEqual(obj.animation_data.action.name, "walk")  # nothing added on failure
        bpy.ops.object.armature_add()
        with self.assertRaisesRegex(RuntimeError, "'Armature' has no action to edit"):
            bpy.ops.motionedit.edit_action(instruction="walk", server=self.server.address)
        bpy.context.active_object.animation_data_create()
        bpy.context.active_object.animation_data.action = bpy.data.actions.new("wave")
        with self.assertRaisesRegex(RuntimeError, "not an SMPL armature: it lacks the bones pelvis.*no known scheme"):
            bpy.ops.motionedit.edit_action(instruction="walk", server=self.server.address)

    def test_the_panel_and_settings_are_registered(self):
        self.assertTrue(hasattr(bpy.types, "MOTIONEDIT_PT_panel"))
        self.assertEqual(bpy.context.scene.motionedit.server, "127.0.0.1:50051")


if __name__ == "__main__":
    result = unittest.main(argv=[sys.argv[0]], exit=False, verbosity=2).result
    if not result.wasSuccessful():
        raise SystemExit(1)
