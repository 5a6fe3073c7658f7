"""The SMPL 22-joint body skeleton the service works in (docs/formats.md)."""

JOINT_NAMES = (
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck",
    "left_collar", "right_collar", "head", "left_shoulder", "right_shoulder",
    "left_elbow", "right_elbow", "left_wrist", "right_wrist",
)
JOINT_PARENTS = (-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19)
NUM_JOINTS = len(JOINT_NAMES)
POSE_COLUMNS = 3 * NUM_JOINTS  # 66: axis-angle, root first
FEATURE_DIMS = 207             # the model's per-frame features (docs/motion-representation.md)
MODEL_FPS = 30.0               # the rate of features (.npy) files
