"""Rotation conversions on numpy arrays (float64), the service's conventions:
axis-angle vectors, 3x3 matrices acting on column vectors, R = Rz * Rx * Ry for
BVH's usual channel order. Pure functions; thread-safe."""

import numpy as np


def axis_rotation(axis, angle):
    """Matrices (..., 3, 3) of rotations by `angle` (radians, any shape) about 'X', 'Y' or 'Z'."""
    angle = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    rows = {
        "X": ((one, zero, zero), (zero, c, -s), (zero, s, c)),
        "Y": ((c, zero, s), (zero, one, zero), (-s, zero, c)),
        "Z": ((c, -s, zero), (s, c, zero), (zero, zero, one)),
    }[axis]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def axis_angle_to_matrix(v):
    """Rodrigues: axis-angle vectors (..., 3) to matrices (..., 3, 3)."""
    v = np.asarray(v, dtype=np.float64)
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    axis = np.divide(v, angle, out=np.zeros_like(v), where=angle > 1e-12)
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    zero = np.zeros_like(x)
    k = np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2)
    a = angle[..., None]
    eye = np.broadcast_to(np.eye(3), k.shape)
    return eye + np.sin(a) * k + (1 - np.cos(a)) * (k @ k)


def matrix_to_axis_angle(r):
    """Matrices (..., 3, 3) to axis-angle vectors (..., 3), angle in [0, pi];
    through a quaternion (Shepperd's method), so robust near 0 and pi."""
    r = np.asarray(r, dtype=np.float64)
    m = r.reshape(-1, 3, 3)
    q = np.empty((m.shape[0], 4))  # w, x, y, z
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], -1)
    case = np.where(tr > diag.max(-1), 3, diag.argmax(-1))
    for i, mi in enumerate(m):
        c = case[i]
        if c == 3:
            s = 2.0 * np.sqrt(max(1.0 + tr[i], 1e-300))
            q[i] = (0.25 * s, (mi[2, 1] - mi[1, 2]) / s, (mi[0, 2] - mi[2, 0]) / s, (mi[1, 0] - mi[0, 1]) / s)
        else:
            a, b, d = c, (c + 1) % 3, (c + 2) % 3
            s = 2.0 * np.sqrt(max(1.0 + mi[a, a] - mi[b, b] - mi[d, d], 1e-300))
            qv = np.empty(3)
            qv[a] = 0.25 * s
            qv[b] = (mi[b, a] + mi[a, b]) / s
            qv[d] = (mi[d, a] + mi[a, d]) / s
            q[i] = ((mi[d, b] - mi[b, d]) / s, *qv)
    q[q[:, 0] < 0] *= -1  # w >= 0: the angle lies in [0, pi]
    vec = q[:, 1:]
    sin_half = np.linalg.norm(vec, axis=-1)
    angle = 2.0 * np.arctan2(sin_half, q[:, 0])
    scale = np.where(sin_half > 1e-12, angle / np.maximum(sin_half, 1e-300), 2.0)
    return (vec * scale[:, None]).reshape(r.shape[:-2] + (3,))
