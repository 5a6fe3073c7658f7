"""Source motions for an edit, from a file or a dict, as the wire's Motion:
  .npz   AMASS-style: `poses` N x C axis-angle (C in 66, 72, 156, 165: the first
         66 columns are used), `trans` N x 3 metres z-up, `mocap_framerate` or
         `mocap_frame_rate`;
  .npy   N x 207 model features at the model's 30 fps (docs/motion-representation.md);
  .bvh   BVH of the SMPL skeleton, or of another humanoid rig (retargeted, _bvh.py);
  dict   `poses`, `trans` and `mocap_framerate` (or `mocap_frame_rate`, `fps`).
Bad input raises SourceError naming the file and the problem, before any call.
Pure functions apart from the named files; thread-safe."""

import os

import numpy as np

from . import _bvh
from ._skeleton import FEATURE_DIMS, MODEL_FPS, POSE_COLUMNS

_POSE_WIDTHS = (66, 72, 156, 165)


class SourceError(ValueError):
    """A source motion that cannot be sent; the message names it and the problem."""


class Source:
    """A motion ready for the wire: poses (N x 66) + trans (N x 3), or features
    (N x 207), float32, at `fps`. Immutable after construction."""

    def __init__(self, fps, poses=None, trans=None, features=None):
        self.fps = float(fps)
        self.poses, self.trans, self.features = poses, trans, features

    @property
    def num_frames(self):
        return len(self.features if self.features is not None else self.poses)

    def fill(self, motion):
        """Writes this source into a motionedit.v1.Motion message."""
        motion.fps = self.fps
        motion.num_frames = self.num_frames
        if self.features is not None:
            motion.features.extend(self.features.ravel().tolist())
        else:
            motion.poses.extend(self.poses.ravel().tolist())
            motion.trans.extend(self.trans.ravel().tolist())


def _array(value, name, where):
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SourceError(f"{where}: `{name}` is not a numeric array") from None
    if not np.isfinite(a).all():
        raise SourceError(f"{where}: `{name}` holds values that are not finite")
    return a


def _frame_rate(mapping, where, keys=("mocap_framerate", "mocap_frame_rate", "fps")):
    for key in keys:
        if key in mapping:
            v = _array(mapping[key], key, where)
            if v.size != 1:
                raise SourceError(f"{where}: `{key}` must be one number, got shape {v.shape}")
            fps = float(v.ravel()[0])
            if not fps > 0:
                raise SourceError(f"{where}: `{key}` must be > 0, got {fps:g}")
            return fps
    raise SourceError(f"{where}: no frame rate (expected one of {', '.join(keys)})")


def _from_poses(mapping, where, keys):
    if "poses" not in mapping or "trans" not in mapping:
        raise SourceError(f"{where}: needs `poses` and `trans` (has {', '.join(sorted(mapping)) or 'nothing'})")
    poses = _array(mapping["poses"], "poses", where)
    trans = _array(mapping["trans"], "trans", where)
    if poses.ndim != 2 or poses.shape[1] not in _POSE_WIDTHS:
        raise SourceError(f"{where}: `poses` must be N x 66 (or 72, 156, 165) axis-angle, got shape {poses.shape}")
    if len(poses) == 0:
        raise SourceError(f"{where}: the motion has no frames")
    if trans.shape != (len(poses), 3):
        raise SourceError(f"{where}: `trans` must be {len(poses)} x 3 to match `poses`, got shape {trans.shape}")
    return Source(_frame_rate(mapping, where, keys), poses[:, :POSE_COLUMNS].astype(np.float32),
                  trans.astype(np.float32))


def load_source(source, joint_map=None):
    """A Source from a path (.npz, .npy, .bvh) or a dict (see the module doc).
    joint_map: for a BVH of another rig whose names are not recognised (a dict,
    JSON text or a .json path: {"<smpl joint>": "<rig joint>"})."""
    if isinstance(source, Source):
        return source
    if isinstance(source, dict):
        return _from_poses(source, "source", ("mocap_framerate", "mocap_frame_rate", "fps"))
    if not isinstance(source, (str, os.PathLike)):
        raise SourceError(f"source must be a path or a dict, got {type(source).__name__}")
    path = os.fspath(source)
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".npz", ".npy", ".bvh"):
        raise SourceError(f"{path}: unknown motion format '{ext}' (expected .npz, .npy or .bvh)")
    if not os.path.isfile(path):
        raise SourceError(f"{path}: no such file")
    if ext == ".bvh":
        try:
            poses, trans, fps = _bvh.read_bvh(path, joint_map)
        except _bvh.BvhError as e:
            raise SourceError(str(e)) from None
        return Source(fps, poses.astype(np.float32), trans.astype(np.float32))
    try:
        loaded = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as e:
        raise SourceError(f"{path}: not a readable {ext} file ({e})") from None
    if ext == ".npz":
        with loaded:
            return _from_poses({k: loaded[k] for k in loaded.files if k in (
                "poses", "trans", "mocap_framerate", "mocap_frame_rate")}, path,
                ("mocap_framerate", "mocap_frame_rate"))
    features = _array(loaded, "features", path)
    if features.ndim != 2 or features.shape[1] != FEATURE_DIMS or len(features) == 0:
        raise SourceError(f"{path}: features must be N x {FEATURE_DIMS} with N > 0, got shape {features.shape}")
    return Source(MODEL_FPS, features=features.astype(np.float32))


def save_npz(path, poses, trans, fps, joints=None, **extra):
    """Writes an AMASS-style .npz: `poses` N x 66, `trans` N x 3,
    `mocap_framerate`, optional `joints` N x 22 x 3 and extra arrays; float64
    as AMASS stores them. Written to a temporary name and renamed, so a reader
    never sees half a file."""
    arrays = {"poses": np.asarray(poses, np.float64), "trans": np.asarray(trans, np.float64),
              "mocap_framerate": np.float64(fps)}
    if joints is not None:
        arrays["joints"] = np.asarray(joints, np.float64)
    arrays.update({k: np.asarray(v) for k, v in extra.items()})
    path = os.fspath(path)
    tmp = f"{path}.tmp-{os.getpid()}.npz"
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
