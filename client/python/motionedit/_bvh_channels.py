"""A BVH joint's channels applied to its frames (numpy): the joint's local
position (the OFFSET, position channels replacing its axes) and rotation
(the rotation channels multiplied in the order listed, degrees). Pure; thread-safe."""

import numpy as np

from . import _rotation


def apply_channels(offset, channels, data, col):
    """(positions N x 3, rotations N x 3 x 3, next column) of one joint, its
    channels read from data[:, col:]."""
    frames = len(data)
    pos = np.broadcast_to(np.asarray(offset, np.float64), (frames, 3)).copy()
    rot = np.broadcast_to(np.eye(3), (frames, 3, 3)).copy()
    for ch in channels:
        v = data[:, col]
        col += 1
        if ch.endswith("position"):
            pos[:, "XYZ".index(ch[0])] = v
        else:
            rot = rot @ _rotation.axis_rotation(ch[0], np.radians(v))
    return pos, rot, col
