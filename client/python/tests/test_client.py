"""The Python client against a real motionedit-server on loopback, with the
bundled model (ctest PythonClient). Environment: PYTHONPATH=build/python,
MOTIONEDIT_SERVER and MOTIONEDIT_CLI (the binaries), MOTIONEDIT_MODEL (the
checkpoint folder), MOTIONEDIT_SAMPLES (assets/samples). Waits on the
server's log lines, never on time."""

import os
import re
import subprocess
import tempfile
import threading
import unittest

import numpy as np

import motionedit
from motionedit import _rotation

SERVER = os.environ.get("MOTIONEDIT_SERVER", "build/bin/motionedit-server")
CLI = os.environ.get("MOTIONEDIT_CLI", "build/bin/motionedit")
MODEL = os.environ.get("MOTIONEDIT_MODEL", "assets/models/default")
SAMPLES = os.environ.get("MOTIONEDIT_SAMPLES", "assets/samples")
FAST = {"sampler": "dpmpp2m", "steps": 4}


class Server:
    """A motionedit-server process on loopback port 0; its log is read on a
    thread, and waiters are woken by each line."""

    def __init__(self, *args):
        self.log = ""
        self.ended = False
        self._cv = threading.Condition()
        self.proc = subprocess.Popen(
            [SERVER, "--listen=127.0.0.1:0", "--metrics_listen=", "--model=" + MODEL, *args],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        threading.Thread(target=self._read, daemon=True).start()
        if not self.wait_for("motionedit-server: ready", 60):
            self.stop()
            raise RuntimeError("the server did not start:\n" + self.log)
        self.address = "127.0.0.1:" + re.search(r"listening on 127\.0\.0\.1:(\d+)", self.log).group(1)

    def _read(self):
        for line in self.proc.stderr:
            with self._cv:
                self.log += line
                self._cv.notify_all()
        with self._cv:
            self.ended = True
            self._cv.notify_all()

    def wait_for(self, text, timeout=30):
        with self._cv:
            return self._cv.wait_for(lambda: text in self.log or self.ended, timeout) and text in self.log

    def line_with(self, text):
        with self._cv:
            return next((l for l in self.log.splitlines() if text in l), "")

    def stop(self):
        self.proc.terminate()
        self.proc.wait(30)


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = Server("--max_active=2")
        cls.client = motionedit.Client(cls.server.address)
        cls.tmp = tempfile.TemporaryDirectory()
        walk = np.load(os.path.join(SAMPLES, "walk.npz"))
        # A 2-second, 60 fps SMPL-H (156-column) clip, as AMASS stores it.
        cls.walk = {"poses": walk["poses"][:120], "trans": walk["trans"][:120], "mocap_framerate": 60.0}
        cls.walk_path = os.path.join(cls.tmp.name, "walk.npz")
        np.savez(cls.walk_path, **cls.walk, betas=np.zeros(16), gender=np.array("neutral"))

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()
        cls.tmp.cleanup()

    def test_info_and_health(self):
        info = self.client.info()
        self.assertEqual(info.fps, 30.0)
        self.assertIn("dpmpp2m", info.samplers)
        self.assertEqual(info.limits.max_active, 2)
        self.assertGreater(info.limits.max_frames, 0)
        self.assertEqual(info.config["architecture"], info.architecture)
        self.assertEqual(self.client.health(), "SERVING")
        self.assertEqual(self.client.health("no.such.Service"), "SERVICE_UNKNOWN")

    def test_edit_streams_progress_in_order_and_returns_the_source_rate(self):
        steps = []
        queued = []
        r = self.client.edit(self.walk_path, "raise your left arm higher", **FAST, seed=7,
                             request_id="py-walk", on_progress=lambda s, t: steps.append((s, t)),
                             on_queued=queued.append)
        self.assertEqual(len(queued), 1)
        self.assertTrue(steps)
        self.assertEqual([s for s, _ in steps], sorted(set(s for s, _ in steps)))  # strictly increasing
        self.assertEqual(steps[-1], (4, 4))
        self.assertEqual(r.request_id, "py-walk")
        self.assertEqual(r.steps, 4)
        self.assertEqual(r.fps, 60.0)
        self.assertEqual(r.poses.shape, (120, 66))
        self.assertEqual(r.trans.shape, (120, 3))
        self.assertEqual(r.joints.shape, (120, 22, 3))
        self.assertEqual(r.joint_change.shape, (21,))
        self.assertEqual(r.features.shape, (60, 207))  # 2 s at the model's 30 fps
        self.assertEqual(len(r.frame_similarity), 60)
        self.assertTrue(np.isfinite(r.poses).all())
        self.assertEqual(set(r.source_distance.groups),
                         {"root", "torso", "left_arm", "right_arm", "left_leg", "right_leg"})
        # The edit stands where the source did.
        np.testing.assert_allclose(r.trans[0, :2], self.walk["trans"][0, :2], atol=1e-3)
        # Same seed, same edit.
        again = self.client.edit(self.walk, "raise your left arm higher", **FAST, seed=7)
        np.testing.assert_allclose(again.poses, r.poses, atol=1e-5)
        # save_npz writes an AMASS-style file that reads back as a source.
        out = os.path.join(self.tmp.name, "edit.npz")
        r.save_npz(out)
        with np.load(out) as saved:
            self.assertEqual(set(saved.files) >= {"poses", "trans", "mocap_framerate", "joints"}, True)
            self.assertEqual(saved["poses"].dtype, np.float64)
            self.assertEqual(float(saved["mocap_framerate"]), 60.0)
            np.testing.assert_allclose(saved["joints"], r.joints, atol=1e-6)
        self.assertEqual(motionedit.load_source(out).num_frames, 120)
        # save_bvh writes what the C++ reader (motionedit convert) reads back as the edit.
        bvh = os.path.join(self.tmp.name, "edit.bvh")
        r.save_bvh(bvh)
        back = os.path.join(self.tmp.name, "edit_back.npz")
        done = subprocess.run([CLI, "convert", bvh, back], capture_output=True, text=True)
        self.assertEqual(done.returncode, 0, done.stderr)
        with np.load(back) as b:
            got = _rotation.axis_angle_to_matrix(b["poses"].reshape(-1, 22, 3))
            np.testing.assert_allclose(b["trans"], r.trans, atol=1e-5)
        want = _rotation.axis_angle_to_matrix(r.poses.reshape(-1, 22, 3))
        self.assertLess(np.abs(got - want).max(), 1e-4)

    def test_every_source_form(self):
        # A features .npy (at the model's 30 fps) and a BVH written by the CLI.
        feats = os.path.join(self.tmp.name, "walk.npy")
        np.save(feats, self.client.edit(self.walk, "walk", **FAST, seed=1).features)
        bvh = os.path.join(self.tmp.name, "walk.bvh")
        done = subprocess.run([CLI, "convert", self.walk_path, bvh], capture_output=True, text=True)
        self.assertEqual(done.returncode, 0, done.stderr)
        # The BVH reads back as the source: the same rotations and path.
        src = motionedit.load_source(bvh)
        self.assertEqual(src.fps, 60.0)
        want = _rotation.axis_angle_to_matrix(self.walk["poses"][:, :66].reshape(-1, 22, 3))
        got = _rotation.axis_angle_to_matrix(src.poses.reshape(-1, 22, 3))
        self.assertLess(np.abs(got - want).max(), 1e-4)
        np.testing.assert_allclose(src.trans, self.walk["trans"], atol=1e-5)
        for source, frames, fps in ((feats, 60, 30.0), (bvh, 120, 60.0), (self.walk, 120, 60.0)):
            r = self.client.edit(source, "turn left", **FAST)
            self.assertEqual((r.num_frames, r.fps), (frames, fps), source if isinstance(source, str) else "dict")
        # Another output rate, and a target length at the model's rate.
        r = self.client.edit(self.walk, "walk faster", **FAST, output_fps=30, target_frames=45)
        self.assertEqual((r.num_frames, r.fps), (45, 30.0))

    def test_errors_carry_the_code_and_name_the_problem(self):
        with self.assertRaises(motionedit.EditError) as e:
            self.client.edit(self.walk, "", **FAST)
        self.assertEqual(e.exception.code, "INVALID_ARGUMENT")
        self.assertIn("instruction", e.exception.details)
        with self.assertRaises(motionedit.EditError) as e:
            self.client.edit(self.walk, "walk", sampler="euler")
        self.assertEqual(e.exception.code, "INVALID_ARGUMENT")
        self.assertIn("euler", e.exception.details)
        with self.assertRaises(motionedit.EditError) as e:
            self.client.edit(self.walk, "walk", steps=10 ** 6)
        self.assertEqual(e.exception.code, "INVALID_ARGUMENT")
        self.assertIn("steps", e.exception.details)
        # Refused locally, before any call: a missing file, a bad array, a bad option.
        for source, words in ((os.path.join(self.tmp.name, "none.npz"), "no such file"),
                              ({"poses": np.zeros((5, 10)), "trans": np.zeros((5, 3)), "fps": 30}, "poses"),
                              ({"poses": np.zeros((5, 66)), "trans": np.zeros((5, 3))}, "frame rate"),
                              ("motion.fbx", "unknown motion format")):
            with self.assertRaises(motionedit.EditError) as e:
                self.client.edit(source, "walk")
            self.assertEqual(e.exception.code, "INVALID_ARGUMENT")
            self.assertIn(words, e.exception.details)
        with self.assertRaises(motionedit.EditError) as e:
            self.client.edit(self.walk, "walk", seed=-1)
        self.assertIn("seed", e.exception.details)
        bad_bvh = os.path.join(self.tmp.name, "mixamo.bvh")
        with open(bad_bvh, "w") as f:
            f.write("HIERARCHY\nROOT mixamorig:Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
                    "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n")
        with self.assertRaises(motionedit.EditError) as e:
            self.client.edit(bad_bvh, "walk")
        self.assertIn("lacks LeftUpLeg", e.exception.details)
        self.assertIn("joint map", e.exception.details)
        # No server there: UNAVAILABLE after the retries.
        with motionedit.Client("127.0.0.1:1", max_attempts=2, initial_backoff=0.01) as nobody:
            with self.assertRaises(motionedit.EditError) as e:
                nobody.info()
            self.assertEqual(e.exception.code, "UNAVAILABLE")

    def test_an_exception_in_on_progress_cancels_the_edit(self):
        class Stop(Exception):
            pass

        def stop_at_two(step, total):
            if step >= 2:
                raise Stop()

        with self.assertRaises(Stop):
            self.client.edit(self.walk, "walk slower", sampler="ddpm", steps=300, request_id="py-cancel",
                             on_progress=stop_at_two)
        # The server ends the edit as CANCELLED (its request log says so) and keeps serving.
        self.assertTrue(self.server.wait_for('"request_id":"py-cancel"'), self.server.log)
        self.assertIn('"status":"CANCELLED"', self.server.line_with('"request_id":"py-cancel"'))
        self.assertEqual(self.client.edit(self.walk, "walk", **FAST).num_frames, 120)

    def test_edit_many_keeps_the_input_order_and_yields_errors(self):
        items = [dict(source=self.walk, instruction="walk", request_id=f"many-{i}", target_frames=30 + 3 * i,
                      output_fps=30, **FAST) for i in range(6)]
        items[2]["instruction"] = ""  # this one fails; the others go on
        items.append((self.walk_path, "squat"))
        out = list(self.client.edit_many(items, concurrency=3))
        self.assertEqual(len(out), 7)
        for i, r in enumerate(out[:6]):
            if i == 2:
                self.assertIsInstance(r, motionedit.EditError)
                self.assertEqual(r.code, "INVALID_ARGUMENT")
            else:
                self.assertIsInstance(r, motionedit.EditResult)
                self.assertEqual((r.request_id, r.num_frames), (f"many-{i}", 30 + 3 * i))
        self.assertIsInstance(out[6], motionedit.EditResult)
        self.assertEqual(out[6].num_frames, 120)


MIXAMO = {"pelvis": "Hips", "left_hip": "LeftUpLeg", "right_hip": "RightUpLeg", "spine1": "Spine",
          "left_knee": "LeftLeg", "right_knee": "RightLeg", "spine2": "Spine1", "left_ankle": "LeftFoot",
          "right_ankle": "RightFoot", "spine3": "Spine2", "left_foot": "LeftToeBase", "right_foot": "RightToeBase",
          "neck": "Neck", "left_collar": "LeftShoulder", "right_collar": "RightShoulder", "head": "Head",
          "left_shoulder": "LeftArm", "right_shoulder": "RightArm", "left_elbow": "LeftForeArm",
          "right_elbow": "RightForeArm", "left_wrist": "LeftHand", "right_wrist": "RightHand"}


def as_mixamo_cm(smpl_bvh_text, prefix="mixamorig:"):
    """Our BVH export renamed to Mixamo's joints, in centimetres."""
    out, in_motion = [], False
    for line in smpl_bvh_text.splitlines():
        words = line.split()
        if in_motion and len(words) > 6:
            words[:3] = [f"{float(v) * 100:.6f}" for v in words[:3]]
            out.append(" ".join(words))
            continue
        if words[:1] in (["ROOT"], ["JOINT"]):
            line = line.replace(words[1], prefix + MIXAMO[words[1]])
        elif words[:1] == ["OFFSET"]:
            line = line.replace(" ".join(words[1:]), " ".join(f"{float(v) * 100:.6f}" for v in words[1:]))
        elif words[:1] == ["MOTION"]:
            in_motion = True
        out.append(line)
    return "\n".join(out) + "\n"


class RetargetTest(unittest.TestCase):
    """The Python retargeting against the C++ one (motionedit convert) on a Mixamo rig."""

    def test_python_and_cpp_agree_on_a_mixamo_rig(self):
        with tempfile.TemporaryDirectory() as tmp:
            walk = np.load(os.path.join(SAMPLES, "walk.npz"))
            np.savez(os.path.join(tmp, "w.npz"), poses=walk["poses"][:60], trans=walk["trans"][:60],
                     mocap_framerate=60.0)
            done = subprocess.run([CLI, "convert", os.path.join(tmp, "w.npz"), os.path.join(tmp, "w.bvh")],
                                  capture_output=True, text=True)
            self.assertEqual(done.returncode, 0, done.stderr)
            with open(os.path.join(tmp, "w.bvh")) as f:
                text = as_mixamo_cm(f.read())
            rig = os.path.join(tmp, "mixamo.bvh")
            with open(rig, "w") as f:
                f.write(text)
            done = subprocess.run([CLI, "convert", rig, os.path.join(tmp, "cpp.npz")], capture_output=True, text=True)
            self.assertEqual(done.returncode, 0, done.stderr)
            self.assertIn("retargeted a mixamo rig (units cm", done.stderr)
            with np.load(os.path.join(tmp, "cpp.npz")) as cpp:
                want_poses, want_trans = cpp["poses"], cpp["trans"]
            src = motionedit.load_source(rig)
            self.assertEqual((src.num_frames, src.fps), (60, 60.0))
            got = _rotation.axis_angle_to_matrix(src.poses.reshape(-1, 22, 3))
            want = _rotation.axis_angle_to_matrix(want_poses.reshape(-1, 22, 3))
            self.assertLess(np.abs(got - want).max(), 1e-4)
            np.testing.assert_allclose(src.trans, want_trans, atol=1e-4)
            # The rig's own names through a joint map give the same motion.
            plain = text.replace("mixamorig:", "rig_")
            path = os.path.join(tmp, "plain.bvh")
            with open(path, "w") as f:
                f.write(plain)
            with self.assertRaises(motionedit.SourceError):
                motionedit.load_source(path)
            mapped = motionedit.load_source(path, joint_map={k: "rig_" + v for k, v in MIXAMO.items()})
            np.testing.assert_allclose(mapped.poses, src.poses, atol=1e-6)


class BvhTest(unittest.TestCase):
    def test_bad_files_name_the_problem(self):
        base = ("HIERARCHY\nROOT pelvis\n{\nOFFSET 0 1 0\nCHANNELS 6 Xposition Yposition Zposition "
                "Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 1 0 0 0 0\n")
        with self.assertRaises(motionedit.BvhError) as e:
            motionedit.parse_bvh(base, "x.bvh")
        self.assertIn("lacks joints", str(e.exception))
        self.assertIn("x.bvh", str(e.exception))
        with self.assertRaises(motionedit.BvhError) as e:
            motionedit.parse_bvh(base.replace("ROOT pelvis", "ROOT left_knee"))
        self.assertIn("wrong parent", str(e.exception))
        with self.assertRaises(motionedit.BvhError) as e:
            motionedit.parse_bvh("HIERARCHY\nROOT pelvis\n{\nOFFSET 0 nan 0\n")
        self.assertIn("not finite", str(e.exception))

    def test_rotations_round_trip(self):
        rng = np.random.default_rng(1)
        v = rng.normal(size=(500, 3))
        v *= rng.uniform(0, np.pi, (500, 1)) / np.linalg.norm(v, axis=1, keepdims=True)
        v[0] = (np.pi, 0, 0)
        v[1] = 0
        m = _rotation.axis_angle_to_matrix(v)
        self.assertLess(np.abs(_rotation.axis_angle_to_matrix(_rotation.matrix_to_axis_angle(m)) - m).max(), 1e-9)


if __name__ == "__main__":
    unittest.main()
