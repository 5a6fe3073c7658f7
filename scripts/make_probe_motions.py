#!/usr/bin/env python3
"""Write a small, independent probe set of 3D human motions (AMASS-style .npz).

Usage:  python3 scripts/make_probe_motions.py assets/probes

Every motion is hand-authored here from joint-angle curves and a few
biomechanical rules of thumb (gait phases, pelvic rotation and obliquity, arm
swing, foot roll).  Nothing is taken from the project's own data generator.

Legs of the stepping/standing motions are placed by a small analytic leg IK:
we author where each foot is (planted positions, heel-strike / foot-flat /
heel-off / toe-off pitch curve, swing arc) and the pelvis path, then solve hip,
knee and ankle rotations so planted feet do not slide.  Everything else
(spine, neck, head, collars, arms, wrists, fingers) is authored directly as
joint angles.  A small band-limited "capture jitter" is added: on the
pelvis and the leg IK targets before the IK, on the other joints at the end.

Conventions (docs/motion-representation.md): SMPL joint order, local
axis-angle rotations in the parent frame, T-pose rest, body frame y up / +z
forward / +x left, world z-up, trans = pelvis position.

In the body frame the anatomical rotations used below are:
  hip / shoulder flexion (limb forward) ... negative rotation about x
  knee flexion (shin backward) ............ positive x
  ankle plantarflexion (toes down) ........ positive x (foot pitch)
  spine / neck flexion (bend forward) ..... positive x
  axial turn to the left .................. positive y
  left collar up: +z; right collar up: -z
Arms are posed by aiming the upper arm and forearm (see arm_from_dirs).
"""

import json
import os
import sys

import numpy as np

D = np.pi / 180.0          # degrees -> radians
J = 22                     # body joints
NAMES = ["pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee",
         "spine2", "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot",
         "neck", "left_collar", "right_collar", "head", "left_shoulder",
         "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist"]
PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]
IDX = {n: i for i, n in enumerate(NAMES)}
SIDES = {"left": +1.0, "right": -1.0}   # sign of body x for the side

ROOT_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# --------------------------------------------------------------------------
# Rotation helpers (vectorised over frames)
# --------------------------------------------------------------------------

def _axis_rot(a, i, j):
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    k = 3 - i - j
    R[..., k, k] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rx(a):
    return _axis_rot(a, 1, 2)


def ry(a):
    return _axis_rot(a, 2, 0)


def rz(a):
    return _axis_rot(a, 0, 1)


def mm(*Ms):
    out = Ms[0]
    for M in Ms[1:]:
        out = np.matmul(out, M)
    return out


def mv(R, v):
    """Apply rotations (..., 3, 3) to vectors (..., 3)."""
    return np.einsum("...ij,...j->...i", R, v)


def tr(R):
    return np.swapaxes(R, -1, -2)


def rot_xyz(x=0.0, y=0.0, z=0.0):
    """Joint rotation from flex (x), axial twist (y) and side bend (z), degrees.
    Composed as Ry(twist) Rx(flex) Rz(side)."""
    x, y, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float),
                                  np.asarray(z, float))
    return mm(ry(y * D), rx(x * D), rz(z * D))


def aa_to_mat(aa):
    aa = np.asarray(aa, float)
    th = np.linalg.norm(aa, axis=-1, keepdims=True)
    k = np.where(th > 1e-12, aa / np.maximum(th, 1e-12), 0.0)
    K = np.zeros(aa.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -k[..., 2], k[..., 1]
    K[..., 1, 0], K[..., 1, 2] = k[..., 2], -k[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -k[..., 1], k[..., 0]
    th = th[..., None]
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * (K @ K)


def mat_to_aa(R):
    """Rotation matrices -> axis-angle via Shepperd's quaternion method."""
    shp = R.shape[:-2]
    R = R.reshape(-1, 3, 3)
    t = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
    cand = np.stack([t, R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]], 1)
    k = cand.argmax(1)
    q = np.zeros((len(R), 4))
    m = k == 0
    s = np.sqrt(1 + t[m]) * 2
    q[m] = np.stack([s / 4, (R[m, 2, 1] - R[m, 1, 2]) / s,
                     (R[m, 0, 2] - R[m, 2, 0]) / s, (R[m, 1, 0] - R[m, 0, 1]) / s], 1)
    m = k == 1
    s = np.sqrt(1 + R[m, 0, 0] - R[m, 1, 1] - R[m, 2, 2]) * 2
    q[m] = np.stack([(R[m, 2, 1] - R[m, 1, 2]) / s, s / 4,
                     (R[m, 0, 1] + R[m, 1, 0]) / s, (R[m, 0, 2] + R[m, 2, 0]) / s], 1)
    m = k == 2
    s = np.sqrt(1 + R[m, 1, 1] - R[m, 0, 0] - R[m, 2, 2]) * 2
    q[m] = np.stack([(R[m, 0, 2] - R[m, 2, 0]) / s, (R[m, 0, 1] + R[m, 1, 0]) / s,
                     s / 4, (R[m, 1, 2] + R[m, 2, 1]) / s], 1)
    m = k == 3
    s = np.sqrt(1 + R[m, 2, 2] - R[m, 0, 0] - R[m, 1, 1]) * 2
    q[m] = np.stack([(R[m, 1, 0] - R[m, 0, 1]) / s, (R[m, 0, 2] + R[m, 2, 0]) / s,
                     (R[m, 1, 2] + R[m, 2, 1]) / s, s / 4], 1)
    q[q[:, 0] < 0] *= -1
    v = q[:, 1:]
    vn = np.linalg.norm(v, axis=1)
    ang = 2 * np.arctan2(vn, q[:, 0])
    f = np.where(vn > 1e-12, ang / np.maximum(vn, 1e-12), 2.0)
    return (v * f[:, None]).reshape(shp + (3,))


def normalize(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


# --------------------------------------------------------------------------
# Time-curve helpers
# --------------------------------------------------------------------------

def smooth01(x):
    """Minimum-jerk ease 0 -> 1 (zero velocity and acceleration at the ends)."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (10 - 15 * x + 6 * x * x)


def ramp(t, t0, t1):
    return smooth01((t - t0) / (t1 - t0))


def hold(t, t0, t1, t2, t3):
    """0 before t0, eases to 1 by t1, holds, eases back to 0 from t2 to t3."""
    return ramp(t, t0, t1) * (1 - ramp(t, t2, t3))


def keys(t, kf):
    """Piecewise cubic Hermite through keyframes [(time, value-or-array), ...].
    Inner tangents from neighbouring keys (Catmull-Rom style, slightly damped so
    it does not overshoot much); zero tangents at the first and last key."""
    ts = np.array([k[0] for k in kf], float)
    vs = np.array([np.atleast_1d(np.asarray(k[1], float)) for k in kf])
    m = np.zeros_like(vs)
    for i in range(1, len(ts) - 1):
        m[i] = 0.8 * (vs[i + 1] - vs[i - 1]) / (ts[i + 1] - ts[i - 1])
    t = np.asarray(t, float)
    out = np.empty(t.shape + vs.shape[1:])
    i = np.clip(np.searchsorted(ts, t) - 1, 0, len(ts) - 2)
    h = ts[i + 1] - ts[i]
    u = np.clip((t - ts[i]) / h, 0, 1)[..., None]
    h = h[..., None]
    h00 = 2 * u**3 - 3 * u**2 + 1
    h10 = u**3 - 2 * u**2 + u
    h01 = -2 * u**3 + 3 * u**2
    h11 = u**3 - u**2
    out = h00 * vs[i] + h10 * h * m[i] + h01 * vs[i + 1] + h11 * h * m[i + 1]
    out = np.where((t < ts[0])[..., None], vs[0], out)
    out = np.where((t > ts[-1])[..., None], vs[-1], out)
    return out[..., 0] if vs.shape[1] == 1 else out


def wander(rng, t, amp, f_lo=0.08, f_hi=0.6, n=4):
    """Slow irregular drift: a few sinusoids at random incommensurate
    frequencies and phases (what postural sway looks like), scaled so that its
    standard deviation is about amp."""
    f = rng.uniform(f_lo, f_hi, n)
    ph = rng.uniform(0, 2 * np.pi, n)
    w = rng.uniform(0.5, 1.0, n)
    x = (w[:, None] * np.sin(2 * np.pi * f[:, None] * t[None] + ph[:, None])).sum(0)
    return amp * x / np.sqrt((w**2).sum() / 2)


def _lowpass(x, fps, cutoff_hz):
    sig = fps / (2 * np.pi * cutoff_hz)
    r = int(np.ceil(3 * sig))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sig) ** 2)
    k /= k.sum()
    xp = np.concatenate([x[r:0:-1], x, x[-2:-r - 2:-1]], 0)
    return np.apply_along_axis(lambda c: np.convolve(c, k, mode="valid"), 0, xp)


def band_noise(rng, n, fps, std, shape=(), lo_hz=1.5, hi_hz=8.0):
    """Band-pass noise with the given std per channel: capture jitter is
    marker noise that survived the solver's smoothing (a few Hz up to ~10 Hz);
    it does not drift, so slower components are removed."""
    x = rng.standard_normal((n,) + tuple(shape))
    y = _lowpass(x, fps, hi_hz)
    y = y - _lowpass(y, fps, lo_hz)
    return std * y / (y.std(0) + 1e-12)


def gauss_smooth(x, sigma_frames):
    if sigma_frames <= 0:
        return x
    r = int(np.ceil(3 * sigma_frames))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma_frames) ** 2)
    k /= k.sum()
    xp = np.concatenate([np.full(r, x[0]), x, np.full(r, x[-1])])
    return np.convolve(xp, k, mode="valid")


def max_filter(x, r):
    xp = np.concatenate([np.full(r, x[0]), x, np.full(r, x[-1])])
    return np.lib.stride_tricks.sliding_window_view(xp, 2 * r + 1).max(1)


# --------------------------------------------------------------------------
# Skeleton and forward kinematics
# --------------------------------------------------------------------------

def load_offsets(path=None):
    path = path or os.path.join(ROOT_DIR, "assets", "skeleton", "default.json")
    with open(path) as f:
        sk = json.load(f)
    scale = {"m": 1.0, "cm": 0.01, "mm": 0.001}[sk.get("units", "m")]
    by = {j["name"]: j for j in sk["joints"]}
    return np.array([by[n]["offset"] for n in NAMES], float) * scale


OFF = load_offsets()


def fk(Rl, trans):
    """Rl (N,22,3,3) local rotations, trans (N,3) -> world rotations, positions."""
    n = len(trans)
    Rw = np.empty((n, J, 3, 3))
    P = np.empty((n, J, 3))
    Rw[:, 0] = Rl[:, 0]
    P[:, 0] = trans + mv(Rl[:, 0], OFF[0])
    for j in range(1, J):
        p = PARENTS[j]
        Rw[:, j] = Rw[:, p] @ Rl[:, j]
        P[:, j] = P[:, p] + mv(Rw[:, p], OFF[j])
    return Rw, P


# --------------------------------------------------------------------------
# World / body helpers
# --------------------------------------------------------------------------

UPRIGHT = rx(90 * D)  # body y -> world z, body +z -> world -y


def heading_fwd(psi):
    """World forward direction for heading psi (0 = facing -y, + = turn left)."""
    return np.stack([np.sin(psi), -np.cos(psi), np.zeros_like(psi)], -1)


def heading_left(psi):
    return np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], -1)


def root_rot(psi, yaw=0.0, tilt=0.0, roll=0.0):
    """Pelvis orientation: heading psi (rad), then in the body frame
    yaw about y (deg, + = turn left), anterior tilt about x (deg, + = forward)
    and obliquity about z (deg, + = left hip up, right hip down)."""
    psi, yaw, tilt, roll = np.broadcast_arrays(*[np.asarray(a, float) for a in (psi, yaw, tilt, roll)])
    return mm(rz(psi), UPRIGHT, ry(yaw * D), rx(tilt * D), rz(roll * D))


# Foot geometry (foot frame = ankle frame; flat foot = heading rotation only).
# With the bundled skeleton a flat foot has the ankle 8 cm and the foot (ball)
# joint 2 cm above the floor.  Contact points: heel under and behind the
# ankle, ball 1 cm under the foot joint.
ANKLE_FLAT = 0.08


def foot_points(side):
    foot = OFF[IDX[side + "_foot"]]
    heel = np.array([0.0, -ANKLE_FLAT, -0.05])
    ball = foot + np.array([0.0, -0.005, 0.0])
    return heel, ball


def foot_rot(yaw, pitch_deg):
    """World rotation of a foot with heading yaw (rad) and pitch (deg, + = toes
    down / heel up)."""
    yaw, pitch_deg = np.broadcast_arrays(np.asarray(yaw, float), np.asarray(pitch_deg, float))
    return mm(rz(yaw), UPRIGHT, rx(pitch_deg * D))


# --------------------------------------------------------------------------
# Feet: planted intervals with foot roll, swing arcs between them
# --------------------------------------------------------------------------

class Stance:
    """One planted interval of one foot.  heel: world xy of the heel contact
    (the point the foot first rolls on); yaw: foot heading; pitch(t) -> degrees
    (negative: on the heel, toes up; positive: heel up, rolling on the ball)."""

    def __init__(self, side, t_on, t_off, heel_xy, yaw, pitch):
        self.side, self.t_on, self.t_off = side, t_on, t_off
        self.heel = np.array([heel_xy[0], heel_xy[1], 0.0])
        self.yaw = float(yaw)
        self.pitch = pitch
        h, b = foot_points(side)
        self.h_off, self.b_off = h, b
        self.ball = self.heel + mv(foot_rot(self.yaw, 0.0), b - h)

    def pose(self, tt):
        tt = np.atleast_1d(np.asarray(tt, float))
        p = self.pitch(tt)
        Rf = foot_rot(np.full_like(tt, self.yaw), p)
        on_heel = self.heel - mv(Rf, self.h_off)     # pivot about the heel
        on_ball = self.ball - mv(Rf, self.b_off)     # pivot about the ball
        ankle = np.where((p <= 0)[:, None], on_heel, on_ball)
        return ankle, Rf, p


def swing_bump(u, peak):
    """Bell 0..1..0 on u in [0,1] with zero slope at both ends, peak at `peak`."""
    b = 2.0 * (1 - peak) / peak
    a = 2.0
    u = np.clip(u, 0, 1)
    f = u**a * (1 - u)**b
    up = a / (a + b)
    return f / (up**a * (1 - up)**b)


def foot_track(t, stances, lift=0.05, lift_peak=0.35, swing_pitch=None):
    """Evaluate one foot over frame times t from its list of stances (sorted).
    Between stances the ankle follows a cubic Hermite arc that starts and ends
    with the velocities of the rolling foot, plus a lift bump; the pitch eases
    from the toe-off angle to the next contact angle."""
    n = len(t)
    ankle = np.zeros((n, 3))
    Rf = np.zeros((n, 3, 3))
    pitch = np.zeros(n)
    contact = np.zeros(n, bool)
    covered = np.zeros(n, bool)
    swing_u = np.full(n, np.nan)
    eps = 1e-3
    for k, st in enumerate(stances):
        m = (t >= st.t_on) & (t <= st.t_off)
        if m.any():
            a, R, p = st.pose(t[m])
            ankle[m], Rf[m], pitch[m] = a, R, p
            contact[m] = True
            covered[m] = True
        if k + 1 < len(stances):
            nx = stances[k + 1]
            m = (t > st.t_off) & (t < nx.t_on)
            if not m.any():
                continue
            T = nx.t_on - st.t_off
            a0, _, p0 = st.pose(st.t_off)
            a0m, _, _ = st.pose(st.t_off - eps)
            a1, _, p1 = nx.pose(nx.t_on)
            a1p, _, _ = nx.pose(nx.t_on + eps)
            v0 = (a0 - a0m)[0] / eps
            v1 = (a1p - a1)[0] / eps
            a0, a1 = a0[0], a1[0]
            u = ((t[m] - st.t_off) / T)[:, None]
            h00 = 2 * u**3 - 3 * u**2 + 1
            h10 = u**3 - 2 * u**2 + u
            h01 = -2 * u**3 + 3 * u**2
            h11 = u**3 - u**2
            pos = h00 * a0 + h10 * T * v0 + h01 * a1 + h11 * T * v1
            # the foot trails a plain cubic a little in mid swing and
            # catches up late (the knee extends over a longer terminal swing)
            w = u - 0.25 * u**2 * (1 - u)
            g00 = 2 * w**3 - 3 * w**2 + 1
            g10 = w**3 - 2 * w**2 + w
            g01 = -2 * w**3 + 3 * w**2
            g11 = w**3 - w**2
            pos_w = g00 * a0 + g10 * T * v0 + g01 * a1 + g11 * T * v1
            pos[:, :2] = pos_w[:, :2]
            pos[:, 2] += lift * swing_bump(u[:, 0], lift_peak)
            ankle[m] = pos
            uu = u[:, 0]
            swing_u[m] = uu
            if swing_pitch is None:
                # plantarflexed at toe-off, back to neutral/dorsiflexed by ~60% swing
                pp = p1[0] + (p0[0] - p1[0]) * (1 - smooth01(uu / 0.6))
            else:
                pp = swing_pitch(uu, p0[0], p1[0])
            d_yaw = (nx.yaw - st.yaw + np.pi) % (2 * np.pi) - np.pi
            yaw = st.yaw + d_yaw * smooth01(uu / 0.8)
            Rf[m] = foot_rot(yaw, pp)
            pitch[m] = pp
            covered[m] = True
    assert covered.all(), "foot schedule does not cover every frame"
    return ankle, Rf, pitch, contact, swing_u


def flat_pitch(t):
    return np.zeros_like(t)


# --------------------------------------------------------------------------
# Leg IK (hip 3 DOF, knee 1 DOF about x, ankle from the wanted foot rotation)
# --------------------------------------------------------------------------

def _knee_terms(side):
    ok = OFF[IDX[side + "_knee"]]
    oa = OFF[IDX[side + "_ankle"]]
    A = ok[0] * oa[0]
    B = ok[1] * oa[1] + ok[2] * oa[2]
    C = ok[2] * oa[1] - ok[1] * oa[2]
    return ok, oa, A, B, C


def leg_reach(side, knee_min_deg=1.0):
    ok, oa, *_ = _knee_terms(side)
    return np.linalg.norm(ok + mv(rx(knee_min_deg * D), oa))


def leg_ik(side, trans, R_root, ankle, R_foot, knee_axis, rng=None, fps=60):
    """Local rotations of hip, knee and ankle so that the ankle lands on
    `ankle` with world rotation R_foot; the knee's flexion axis points along
    knee_axis (world)."""
    ok, oa, A, B, C = _knee_terms(side)
    if rng is not None:        # ~0.5 mm marker noise on the ankle target, ~0.2 deg on the foot
        ankle = ankle + band_noise(rng, len(ankle), fps, 0.0005, (3,))
        R_foot = R_foot @ aa_to_mat(band_noise(rng, len(ankle), fps, 0.2 * D, (3,)))
    hip = trans + mv(R_root, OFF[IDX[side + "_hip"]])
    dvec = ankle - hip
    u = normalize(dvec)
    d = np.linalg.norm(dvec, axis=1)
    # soft reach limit: near full extension the knee angle is hypersensitive
    # to the distance, so saturate smoothly (knee stays >= ~1 deg, the ankle
    # falls at most a few mm short, only ever in swing or at the very edge)
    d_hi, d_lo = leg_reach(side, 1.0), leg_reach(side, 12.0)
    over = np.maximum(d - d_lo, 0.0)
    d = np.where(d > d_lo, d_lo + (d_hi - d_lo) * np.tanh(over / (d_hi - d_lo)), d)
    K = (d**2 - ok @ ok - oa @ oa) / 2 - A
    R0 = np.hypot(B, C)
    delta = np.arctan2(C, B)
    th = delta + np.arccos(np.clip(K / R0, -1, 1))
    v = ok + mv(rx(th), oa)
    l = knee_axis - (knee_axis * u).sum(1, keepdims=True) * u
    l = normalize(l)
    W = np.stack([u, l, np.cross(u, l)], -1)
    vh = normalize(v)
    x = np.array([1.0, 0, 0]) - vh[:, :1] * vh
    x = normalize(x)
    L = np.stack([vh, x, np.cross(vh, x)], -1)
    R_hw = W @ tr(L)
    R_hip = tr(R_root) @ R_hw
    R_knee = rx(th)
    R_ank = tr(R_hw @ R_knee) @ R_foot
    return R_hip, R_knee, R_ank


def swing_ankle(R_ank, swing_u, mid_deg=2.0, mid_u=0.45):
    """In swing the ankle is steered by the shin muscles, not by the floor:
    from its push-off plantarflexion it returns to about neutral by mid-swing
    and holds there until it meets the orientation the heel strike needs.
    The IK's world-pitch ankle is kept on the planted frames; across each
    swing the local ankle rotation follows a cubic (in rotation-vector space
    about the neutral pose) that leaves toe-off and meets heel strike with
    the angular velocity the planted frames have there."""
    R = R_ank.copy()
    sw = ~np.isnan(swing_u)
    n = len(R)
    Rm = rx(mid_deg * D)
    r_all = mat_to_aa(tr(Rm)[None] @ R_ank)          # rotation vectors about neutral
    k = 0
    while k < n:
        if not sw[k]:
            k += 1
            continue
        e = k
        while e + 1 < n and sw[e + 1]:
            e += 1
        u = swing_u[k:e + 1][:, None]
        ra = r_all[k - 1] if k > 0 else r_all[k]
        rb = r_all[e + 1] if e + 1 < n else r_all[e]
        # velocities per unit of swing phase, from the neighbouring planted frames
        du = (swing_u[k + 1] - swing_u[k]) if e > k else 0.05
        wa = (r_all[k - 1] - r_all[k - 2]) / du if k > 1 else np.zeros(3)
        wb = (r_all[e + 2] - r_all[e + 1]) / du if e + 2 < n else np.zeros(3)
        wa = np.clip(wa, -2.0, 2.0) * 0.5
        wb = np.clip(wb, -2.0, 2.0) * 0.5
        out = np.zeros((len(u), 3))
        s1 = np.clip(u / mid_u, 0, 1)
        h00, h10 = 2 * s1**3 - 3 * s1**2 + 1, s1**3 - 2 * s1**2 + s1
        first = h00 * ra + h10 * mid_u * wa
        s2 = np.clip((u - mid_u) / (1 - mid_u), 0, 1)
        h01, h11 = -2 * s2**3 + 3 * s2**2, s2**3 - s2**2
        second = h01 * rb + h11 * (1 - mid_u) * wb
        out = np.where(u < mid_u, first, second)
        R[k:e + 1] = Rm[None] @ aa_to_mat(out)
        k = e + 1
    return R


def clamp_pelvis_height(trans, R_root, ankles, contacts, sides=("left", "right"), knee_min_deg=1.0,
                        fps=60):
    """Lower the pelvis (smoothly) wherever a planted leg could not reach its
    ankle with the knee at least a little bent: a real body cannot
    hyperextend, so it drops the hips instead.  (A swinging foot that is out
    of reach is simply carried a little higher.)"""
    trans = trans.copy()
    zlim = np.full(len(trans), np.inf)
    for side, a, con in zip(sides, ankles, contacts):
        off = mv(R_root, OFF[IDX[side + "_hip"]])
        hxy = trans[:, :2] + off[:, :2] - a[:, :2]
        dmax = leg_reach(side, knee_min_deg)
        zz = a[:, 2] + np.sqrt(np.maximum(dmax**2 - (hxy**2).sum(1), 0.0)) - off[:, 2]
        zlim = np.minimum(zlim, np.where(con, zz, np.inf))
    deficit = np.maximum(0.0, trans[:, 2] - zlim)
    r = max(1, int(0.06 * fps))
    sm = gauss_smooth(max_filter(deficit, r), 0.04 * fps)
    trans[:, 2] -= sm
    trans[:, 2] = np.minimum(trans[:, 2], zlim)
    return trans, float(deficit.max())


# --------------------------------------------------------------------------
# Arms
# --------------------------------------------------------------------------

def sph(side, elev, azim):
    """Unit direction in the thorax frame for a limb of `side`: elev = angle up
    from hanging straight down (deg), azim = 0 lateral, 90 forward, -90 back,
    180 across the body."""
    sx = SIDES[side]
    e, a = np.broadcast_arrays(np.asarray(elev, float) * D, np.asarray(azim, float) * D)
    return np.stack([sx * np.sin(e) * np.cos(a), -np.cos(e), np.sin(e) * np.sin(a)], -1)


def bend_toward(d, target, ang_deg):
    """Rotate direction d toward direction target by ang_deg, within their plane."""
    d = normalize(np.asarray(d, float))
    target = normalize(np.broadcast_to(np.asarray(target, float), d.shape))
    perp = target - (target * d).sum(-1, keepdims=True) * d
    perp = normalize(perp + 1e-9)
    a = np.asarray(ang_deg, float)[..., None] * D
    return np.cos(a) * d + np.sin(a) * perp


def arm_from_dirs(side, d_u, d_f, twist_deg=0.0, hint=(0.0, 0.0, 1.0)):
    """Aim an arm.  d_u: upper-arm direction, d_f: forearm direction, both in the
    thorax (spine3) frame.  Returns (R_shoulder_in_thorax, R_elbow_local).
    The elbow bends in the plane of d_u and d_f (the forearm bends toward the
    upper arm's local +z); twist_deg turns the forearm and hand about the
    forearm axis (supination for positive values on either side)."""
    e1 = normalize(np.asarray(d_u, float))
    df = normalize(np.broadcast_to(np.asarray(d_f, float), e1.shape))
    h = np.broadcast_to(np.asarray(hint, float), e1.shape)
    perp = df - (df * e1).sum(-1, keepdims=True) * e1
    hp = normalize(h - (h * e1).sum(-1, keepdims=True) * e1)
    e3 = normalize(perp + 0.01 * hp)
    th = np.arccos(np.clip((e1 * df).sum(-1), -1, 1))
    if side == "left":
        Rs = np.stack([e1, np.cross(e3, e1), e3], -1)
        Re = ry(-th) @ rx(np.broadcast_to(-np.asarray(twist_deg, float) * D, th.shape))
    else:
        Rs = np.stack([-e1, np.cross(e1, e3), e3], -1)
        Re = ry(th) @ rx(np.broadcast_to(-np.asarray(twist_deg, float) * D, th.shape))
    return Rs, Re


class Body:
    """Local rotations for one clip, filled joint by joint."""

    def __init__(self, n):
        self.n = n
        self.R = np.tile(np.eye(3), (n, J, 1, 1))
        self.trans = np.zeros((n, 3))

    def set(self, joint, R):
        self.R[:, IDX[joint]] = np.broadcast_to(R, (self.n, 3, 3))

    def arm(self, side, d_u, d_f, twist=0.0, wrist_flex=0.0, wrist_dev=0.0, hint=(0, 0, 1)):
        """Aim the arm (directions in the thorax frame) after the collar has
        been set.  wrist_flex: + bends the hand toward the palm."""
        Rs, Re = arm_from_dirs(side, d_u, d_f, twist, hint)
        Rc = self.R[:, IDX[side + "_collar"]]
        self.set(side + "_shoulder", tr(Rc) @ Rs)
        self.set(side + "_elbow", Re)
        sx = SIDES[side]
        self.set(side + "_wrist", mm(rz(-sx * np.asarray(wrist_flex, float) * D),
                                     ry(np.asarray(wrist_dev, float) * D)))

    def collar(self, side, up=0.0, fwd=0.0):
        """Shoulder girdle: up = elevation (shrug), fwd = protraction (deg)."""
        sx = SIDES[side]
        self.set(side + "_collar", mm(rz(sx * np.asarray(up, float) * D),
                                      ry(-sx * np.asarray(fwd, float) * D)))


def standing_torso(b, t, rng, breath_hz=0.26, breath_amp=1.0):
    """Resting spine curve (lumbar lordosis, thoracic kyphosis, head forward on
    the neck) with breathing: the thorax extends a little and the shoulder
    girdle lifts on each inhale.  Returns the breathing signal (0..1)."""
    br = 0.5 - 0.5 * np.cos(2 * np.pi * breath_hz * t + rng.uniform(0, 6.28)
                            + 0.4 * np.sin(2 * np.pi * 0.07 * t))
    b.set("spine1", rot_xyz(-4 + 0.3 * br * breath_amp + wander(rng, t, 0.5), wander(rng, t, 0.6),
                            wander(rng, t, 0.4)))
    b.set("spine2", rot_xyz(1.5 - 0.6 * br * breath_amp, wander(rng, t, 0.5), wander(rng, t, 0.3)))
    b.set("spine3", rot_xyz(4.0 - 0.8 * br * breath_amp, wander(rng, t, 0.4), 0.0))
    b.set("neck", rot_xyz(11 + 0.5 * br * breath_amp, 0.0, 0.0))
    b.set("head", rot_xyz(-9.0, 0.0, 0.0))
    return br


# --------------------------------------------------------------------------
# Hands (SMPL-H: 15 joints per hand after the 22 body joints)
# order per hand: index1-3, middle1-3, pinky1-3, ring1-3, thumb1-3
# --------------------------------------------------------------------------

def hand_pose(side, curl_deg, n, rng, t, spread=1.0, index_curl=None):
    """Finger curls (deg, 0 = flat, ~20 relaxed, ~80 fist) -> (n, 45) axis-angle.
    Curl is about the hand's flexion axis (body z for the T-pose hand);
    the distal joints curl a bit less than the proximal ones, the little
    finger more than the index (natural cascade)."""
    sx = SIDES[side]
    curl = np.broadcast_to(np.asarray(curl_deg, float), (n,))
    icurl = curl if index_curl is None else np.broadcast_to(np.asarray(index_curl, float), (n,))
    out = np.zeros((n, 15, 3))
    finger_gain = {"index": 0.85, "middle": 1.0, "pinky": 1.2, "ring": 1.1}
    splay = {"index": 4.0, "middle": 0.0, "pinky": -8.0, "ring": -4.0}
    k = 0
    for f in ("index", "middle", "pinky", "ring"):
        base = icurl if f == "index" else curl
        for seg, g in enumerate((1.0, 0.9, 0.6)):
            ang = base * finger_gain[f] * g + wander(rng, t, 0.6)
            R = mm(rz(-sx * ang * D), ry(sx * splay[f] * spread * (seg == 0) * D))
            out[:, k] = mat_to_aa(R)
            k += 1
    for seg, g in enumerate((0.5, 0.4, 0.5)):   # thumb: across the palm + flexion
        ang = curl * g + wander(rng, t, 0.5)
        R = mm(ry(-sx * (20 + 0.3 * ang) * D * (seg == 0)), rx(-0.5 * ang * D), rz(-sx * 0.3 * ang * D))
        out[:, k] = mat_to_aa(R)
        k += 1
    return out.reshape(n, 45)


# --------------------------------------------------------------------------
# Gait (walk / jog) generator
# --------------------------------------------------------------------------

def gait(t, fps, rng, speed, curvature, cadence, style):
    """Steady locomotion along a path.

    speed(t) m/s, curvature(t) rad/m (+ = curving left), cadence(v) steps/s.
    style: dict of gait parameters (stance fraction, pelvis motion, foot roll,
    arm swing ...).  Gait phase phi counts strides; the right heel strikes at
    integer phi, the left at phi + 0.5.
    """
    s = style
    dt = 1.0 / fps
    te = np.arange(-3.0, t[-1] + 3.0 + dt / 2, dt)
    i0 = int(round(3.0 / dt))
    v = speed(te)
    kap = curvature(te)
    psi = np.cumsum(kap * v) * dt
    psi += s["psi0"] - psi[i0]
    fwd_e = heading_fwd(psi)
    P = np.cumsum(fwd_e * v[:, None], 0) * dt
    P += np.array([s["xy0"][0], s["xy0"][1], 0.0]) - P[i0]
    phi = np.cumsum(cadence(v) / 2.0) * dt
    phi += s.get("phi0", 0.0) - phi[i0]

    def at(tq, arr):
        return np.stack([np.interp(tq, te, arr[:, c]) for c in range(arr.shape[1])], -1) \
            if arr.ndim == 2 else np.interp(tq, te, arr)

    # ---- foot placements ------------------------------------------------
    st_frac = s["stance"]
    stances = {"left": [], "right": []}
    k0, k1 = int(np.floor(phi[0])) + 1, int(np.ceil(phi[-1])) - 1
    for side, off in (("right", 0.0), ("left", 0.5)):
        sx = SIDES[side]
        for k in range(k0, k1):
            ph = k + off
            t_on = float(np.interp(ph, phi, te))
            t_off = float(np.interp(ph + st_frac, phi, te))
            ps = float(np.interp(t_on, te, psi))
            base = at(t_on, P)
            lead = s["lead"] + rng.normal(0, 0.012)          # step-to-step variability
            width = s["half_width"] + rng.normal(0, 0.008)
            heel = base + heading_fwd(ps) * lead + heading_left(ps) * sx * width
            yaw = ps + sx * (s["toe_out"] + rng.normal(0, 1.5)) * D
            stances[side].append(Stance(side, t_on, t_off, heel[:2], yaw,
                                        _gait_pitch(t_on, t_off, s, rng)))

    feet = {}
    for side in ("left", "right"):
        feet[side] = foot_track(t, stances[side], lift=s["lift"], lift_peak=s["lift_peak"])

    # ---- pelvis ---------------------------------------------------------
    ph = at(t, phi[:, None])[:, 0]
    ps = np.interp(t, te, psi)
    w = 2 * np.pi * ph
    lat = -s["sway"] * np.sin(w - 2 * np.pi * 0.02)            # over the stance foot
    lat += 0.004 * np.sin(w * 0.5 + 1.0)                          # slight left/right asymmetry
    z = s["z0"] - s["bob"] * np.cos(2 * w - 4 * np.pi * s["bob_min"])
    z += wander(rng, t, 0.003, 0.1, 0.5)
    # within-stride speed fluctuation: pelvis surges ahead slightly after double support
    surge = s.get("surge", 0.006) * np.sin(2 * w - 4 * np.pi * (s["bob_min"] + 0.125))
    trans = at(t, P) + heading_left(ps) * lat[:, None] + heading_fwd(ps) * surge[:, None]
    trans[:, 2] = z
    # pelvic rotation: the hip of the swinging leg comes forward with it
    yaw = s["pelvis_yaw"] * np.cos(w - 2 * np.pi * 0.03) + wander(rng, t, 0.8, 0.1, 0.4)
    # obliquity: the swing-side hip drops during single support (+ = left hip up)
    roll = -s["pelvis_roll"] * np.sin(w + 2 * np.pi * 0.05) + 0.2 * np.sin(w * 0.5 + 2.0)
    tilt = s["tilt"] + s["tilt_osc"] * np.cos(2 * w - 4 * np.pi * 0.12) + wander(rng, t, 0.5, 0.1, 0.3)
    # lean into the curve a little (centripetal), proportional to v^2 * kappa
    lean_in = np.interp(t, te, (v**2 * kap)) / 9.81 / D * 0.6
    R_root = root_rot(ps, yaw, tilt, roll - lean_in)
    R_root, trans = jitter_root(R_root, trans, fps, rng)

    trans, worst = clamp_pelvis_height(trans, R_root, [feet["left"][0], feet["right"][0]],
                                       [feet["left"][3], feet["right"][3]], fps=fps)

    b = Body(len(t))
    b.trans = trans
    b.set("pelvis", R_root)
    pel_x = R_root[:, :, 0]
    for side in ("left", "right"):
        ankle, Rf, _, _, su = feet[side]
        kax = normalize(0.5 * Rf[:, :, 0] + 0.5 * pel_x)
        Rh, Rk, Ra = leg_ik(side, trans, R_root, ankle, Rf, kax, rng, fps)
        Ra = swing_ankle(Ra, su, mid_deg=s.get("swing_ankle", 2.0))
        b.set(side + "_hip", Rh)
        b.set(side + "_knee", Rk)
        b.set(side + "_ankle", Ra)
        # toes extend (bend up) while the heel is off the ground
        pitch = feet[side][2]
        b.set(side + "_foot", rx(-np.clip(pitch, 0, 60) * 0.5 * D))

    # ---- trunk: counter-rotation against the pelvis, damped obliquity ------
    thorax_yaw = -s["thorax_yaw"] * np.cos(w - 2 * np.pi * 0.06)
    rel = thorax_yaw - yaw
    side_bend = -0.55 * roll
    lean = s["lean"]
    b.set("spine1", rot_xyz(-5 + 0.4 * lean + 1.0 * np.cos(2 * w), rel * 0.35, side_bend * 0.5))
    b.set("spine2", rot_xyz(1.5 + 0.3 * lean, rel * 0.35, side_bend * 0.3))
    b.set("spine3", rot_xyz(3.5 + 0.3 * lean - 0.6 * np.cos(2 * w), rel * 0.3, side_bend * 0.2))
    # head stabilised in space: undo most of the thorax yaw, keep gaze level
    b.set("neck", rot_xyz(10 + wander(rng, t, 0.8), -0.4 * thorax_yaw + wander(rng, t, 2.0, 0.05, 0.3),
                          0.2 * roll))
    b.set("head", rot_xyz(-8 - 0.5 * lean - 0.5 * tilt + 1.2 * np.cos(2 * w - 1.0), -0.3 * thorax_yaw,
                          0.0))

    # ---- arms: pendular swing, opposite to the legs, a bit asymmetric -----
    for side, sgn, amp_gain, lag in (("left", +1, 1.0, 0.04), ("right", -1, s["arm_asym"], 0.06)):
        # left arm forward at right heel strike (phi = 0)
        c = np.cos(w - 2 * np.pi * lag) * sgn
        swing = s["arm_fwd"] * np.clip(c, 0, None) + s["arm_back"] * np.clip(c, None, 0)
        swing = amp_gain * swing + s["arm_bias"]
        elbow = s["elbow0"] + s["elbow_gain"] * (0.5 + 0.5 * c) + wander(rng, t, 1.5)
        abd = s["arm_abd"] + 2.0 * (0.5 - 0.5 * c) + wander(rng, t, 0.8)
        d_u = sph(side, np.hypot(abd, swing), np.degrees(np.arctan2(swing, abd)))
        fwd_med = np.array([-SIDES[side] * s["forearm_in"], 0.15, 1.0])
        d_f = bend_toward(d_u, fwd_med, elbow)
        b.collar(side, up=-3 + 0.8 * np.cos(2 * w), fwd=5 + 1.5 * c)
        b.arm(side, d_u, d_f, twist=s["forearm_twist"], wrist_flex=8 + 4 * c, wrist_dev=-5)
    info = {"clamp_max_cm": 100 * worst, "stances": stances, "phi": ph}
    return b, info


def _gait_pitch(t_on, t_off, s, rng):
    """Foot pitch during one stance: heel strike with the toes up, roll to flat
    (loading response), flat through mid-stance, heel rise accelerating to
    toe-off (push-off)."""
    p_hs = s["p_hs"] + rng.normal(0, 1.0)
    p_to = s["p_to"] + rng.normal(0, 2.0)
    u_flat, u_heel = s["u_flat"], s["u_heel"]

    def pitch(tt):
        u = (tt - t_on) / (t_off - t_on)
        p = p_hs * (1 - smooth01(u / u_flat))
        x = np.clip((u - u_heel) / (1 - u_heel), 0, 1)
        p = p + p_to * x**1.7
        return p
    return pitch


WALK = dict(stance=0.61, lead=0.24, half_width=0.055, toe_out=7.0, lift=0.05, lift_peak=0.45, swing_ankle=-3.0,
            p_hs=-12.0, p_to=55.0, u_flat=0.14, u_heel=0.52,
            sway=0.019, z0=0.934, bob=0.008, bob_min=0.06, tilt=4.0, tilt_osc=1.2,
            pelvis_yaw=5.5, pelvis_roll=4.5, thorax_yaw=3.5, lean=2.0,
            arm_fwd=17.0, arm_back=13.0, arm_bias=-3.0, arm_asym=0.78, arm_abd=9.0,
            elbow0=14.0, elbow_gain=16.0, forearm_in=0.35, forearm_twist=0.0)

JOG = dict(stance=0.39, lead=0.17, half_width=0.045, toe_out=5.0, lift=0.11, lift_peak=0.32,
           p_hs=-7.0, p_to=50.0, u_flat=0.22, u_heel=0.40,
           sway=0.014, z0=0.905, bob=0.02, bob_min=0.19, tilt=8.0, tilt_osc=2.0,
           pelvis_yaw=7.0, pelvis_roll=4.0, thorax_yaw=6.0, lean=6.0, surge=0.0,
           arm_fwd=30.0, arm_back=22.0, arm_bias=-4.0, arm_asym=0.85, arm_abd=12.0,
           elbow0=72.0, elbow_gain=22.0, forearm_in=0.6, forearm_twist=0.0)


# --------------------------------------------------------------------------
# Standing feet
# --------------------------------------------------------------------------

def standing_feet(t, center_xy, psi, half_width=0.10, toe_out=8.0, pitch_l=flat_pitch,
                  pitch_r=flat_pitch, back=0.0):
    """Both feet planted for the whole clip: heels at +/- half_width either side
    of center (world xy), toes turned out."""
    feet = {}
    st = {}
    for side in ("left", "right"):
        sx = SIDES[side]
        heel = np.asarray(center_xy) + (heading_left(psi) * sx * half_width
                                         - heading_fwd(psi) * (0.05 + back))[:2]
        s = Stance(side, t[0] - 1, t[-1] + 1, heel, psi + sx * toe_out * D,
                   pitch_l if side == "left" else pitch_r)
        st[side] = [s]
        feet[side] = foot_track(t, [s])
    return feet, st


def legs_from_feet(b, feet, rng, knee_mix=0.5, fps=60, clamp=True):
    R_root, b.trans = jitter_root(b.R[:, 0], b.trans, fps, rng)
    b.set("pelvis", R_root)
    if clamp:
        b.trans, worst = clamp_pelvis_height(b.trans, R_root, [feet["left"][0], feet["right"][0]],
                                             [feet["left"][3], feet["right"][3]], fps=fps)
    else:
        worst = 0.0
    pel_x = R_root[:, :, 0]
    for side in ("left", "right"):
        ankle, Rf, pitch, _, su = feet[side]
        kax = normalize(knee_mix * Rf[:, :, 0] + (1 - knee_mix) * pel_x)
        Rh, Rk, Ra = leg_ik(side, b.trans, R_root, ankle, Rf, kax, rng, fps)
        Ra = swing_ankle(Ra, su)
        b.set(side + "_hip", Rh)
        b.set(side + "_knee", Rk)
        b.set(side + "_ankle", Ra)
        b.set(side + "_foot", rx(-np.clip(pitch, 0, 60) * 0.5 * D))
    return worst


def relaxed_arms(b, t, rng, abd=(10.0, 11.0), elbow=(14.0, 18.0), fwd=(3.0, 1.0), amp=1.0):
    """Arms hanging: slightly abducted, a little forward, elbows soft, with a
    faint pendular drift."""
    for side, a, e, f in (("left", abd[0], elbow[0], fwd[0]), ("right", abd[1], elbow[1], fwd[1])):
        sw = f + wander(rng, t, 1.2 * amp, 0.1, 0.5)
        ab = a + wander(rng, t, 0.8 * amp, 0.1, 0.4)
        d_u = sph(side, np.hypot(ab, sw), np.degrees(np.arctan2(sw, ab)))
        d_f = bend_toward(d_u, [-SIDES[side] * 0.35, 0.1, 1.0], e + wander(rng, t, 1.5 * amp))
        b.arm(side, d_u, d_f, wrist_flex=8 + wander(rng, t, 2.0), wrist_dev=-6)


# --------------------------------------------------------------------------
# The motions
# --------------------------------------------------------------------------

def motion_idle(rng):
    """Standing idle, 8 s at 60 fps: two slow weight shifts (pelvis moves over
    one leg, the unloaded hip drops and its knee softens), postural sway,
    breathing, a look to the left and a smaller look to the right."""
    fps, T = 60, 8.0
    t = np.arange(int(T * fps)) / fps
    n = len(t)
    psi0, c = 0.7, np.array([0.4, -1.2])
    b = Body(n)
    # weight: -1 = on the right leg, +1 = on the left leg
    wgt = keys(t, [(0, 0.35), (1.6, 0.45), (2.6, -0.75), (4.6, -0.85), (5.6, 0.1), (6.6, 0.55), (8, 0.6)])
    wgt = wgt + wander(rng, t, 0.08, 0.15, 0.5)
    lat = 0.032 * wgt + wander(rng, t, 0.004, 0.15, 0.6)
    ap = 0.012 + wander(rng, t, 0.006, 0.08, 0.4)                 # antero-posterior sway
    center = np.array([c[0], c[1], 0.0])
    trans = center + heading_left(np.full(n, psi0)) * lat[:, None] + heading_fwd(np.full(n, psi0)) * ap[:, None]
    br = 0.5 - 0.5 * np.cos(2 * np.pi * 0.25 * t + 0.5)
    trans[:, 2] = 0.964 - 0.006 * np.abs(wgt) + 0.0015 * br
    b.trans = trans
    yaw = -2.5 * wgt + wander(rng, t, 1.0, 0.05, 0.2)
    roll = 3.2 * wgt + wander(rng, t, 0.4)
    b.set("pelvis", root_rot(psi0 + 0.03, yaw, 3.0 + wander(rng, t, 0.7, 0.05, 0.3), roll))
    standing_torso(b, t, rng)
    # spine leans back against the pelvic obliquity to keep the head over the feet
    S1 = b.R[:, IDX["spine1"]]
    b.set("spine1", S1 @ rot_xyz(0, 1.2 * wgt, -2.2 * wgt))
    look = keys(t, [(0, 0), (1.2, 0), (1.9, 24), (3.0, 26), (3.7, 3), (5.4, 0), (5.9, -16), (6.8, -14),
                    (7.4, -2), (8, 0)]) + wander(rng, t, 1.0, 0.1, 0.5)
    b.set("neck", rot_xyz(11 + wander(rng, t, 1.0), 0.4 * look - yaw * 0.3, wander(rng, t, 1.0)))
    b.set("head", rot_xyz(-9 + 0.1 * np.abs(look) + wander(rng, t, 1.2), 0.6 * look, 0.08 * look))
    for side in ("left", "right"):
        b.collar(side, up=-3 + 1.2 * br + wander(rng, t, 0.5), fwd=6 + wander(rng, t, 0.6))
    relaxed_arms(b, t, rng, abd=(9.0, 12.0), elbow=(13.0, 20.0), fwd=(4.0, 0.0))
    feet, _ = standing_feet(t, c, psi0, half_width=0.105, toe_out=9.0)
    worst = legs_from_feet(b, feet, rng, knee_mix=0.6, fps=fps)
    hands = np.concatenate([hand_pose("left", 22, n, rng, t), hand_pose("right", 26, n, rng, t)], 1)
    return "idle_stand", fps, b, hands, {"clamp_max_cm": 100 * worst}


def motion_walk_a(rng):
    """Normal walk, 6 s at 120 fps, ~1.25 m/s drifting by +/- 0.08 m/s, nearly
    straight (a slight natural wander of the path)."""
    fps, T = 120, 6.0
    t = np.arange(int(T * fps)) / fps
    ph1, ph2 = rng.uniform(0, 6.28, 2)
    speed = lambda tt: 1.24 + 0.07 * np.sin(2 * np.pi * tt / 5.5 + ph1) + 0.03 * np.sin(2 * np.pi * tt / 1.9 + ph2)
    curv = lambda tt: 0.015 * np.sin(2 * np.pi * tt / 7.0)      # people never walk perfectly straight
    cad = lambda v: 1.84 * (v / 1.25) ** 0.45
    st = dict(WALK, psi0=-2.1, xy0=(1.3, 0.6), phi0=0.12)
    b, info = gait(t, fps, rng, speed, curv, cad, st)
    n = len(t)
    hands = np.concatenate([hand_pose("left", 24, n, rng, t), hand_pose("right", 28, n, rng, t)], 1)
    return "walk_a", fps, b, hands, info


def motion_walk_curve(rng):
    """Walk that starts slow, speeds up and curves gently to the left (about
    50 degrees), then eases off a little.  8 s at 60 fps."""
    fps, T = 60, 8.0
    t = np.arange(int(T * fps)) / fps
    speed = lambda tt: 1.0 + 0.45 * ramp(tt, 0.5, 4.5) - 0.15 * ramp(tt, 5.5, 8.0)
    # curvature bump: total turn ~ 50 deg spread over ~5 m of path
    curv = lambda tt: 0.19 * hold(tt, 1.8, 3.4, 4.6, 6.4)
    cad = lambda v: 1.84 * (v / 1.25) ** 0.45
    st = dict(WALK, psi0=0.4, xy0=(-0.8, 2.0), phi0=0.61, arm_asym=0.7, lead=0.25, z0=0.92)
    b, info = gait(t, fps, rng, speed, curv, cad, st)
    n = len(t)
    hands = np.concatenate([hand_pose("left", 20, n, rng, t), hand_pose("right", 25, n, rng, t)], 1)
    return "walk_curve", fps, b, hands, info


def motion_jog(rng):
    """Easy jog, ~2.4 m/s with a flight phase, forearms carried at ~80-90 deg.
    4.5 s at 120 fps."""
    fps, T = 120, 4.5
    t = np.arange(int(T * fps)) / fps
    ph1 = rng.uniform(0, 6.28)
    speed = lambda tt: 2.35 + 0.12 * np.sin(2 * np.pi * tt / 4.0 + ph1)
    curv = lambda tt: -0.02 + 0.0 * tt
    cad = lambda v: 2.65 * (v / 2.4) ** 0.3
    st = dict(JOG, psi0=1.2, xy0=(-2.0, -0.5), phi0=0.3)
    b, info = gait(t, fps, rng, speed, curv, cad, st)
    n = len(t)
    hands = np.concatenate([hand_pose("left", 40, n, rng, t), hand_pose("right", 45, n, rng, t)], 1)
    return "jog_a", fps, b, hands, info


def motion_squat(rng):
    """Two bodyweight squats, 7 s at 60 fps.  Feet a bit wider than the hips,
    toes out; hips go back and down, the trunk leans forward to keep the
    centre of mass over the feet, knees track over the toes; the arms rise
    forward as a counterweight on the way down and drop on the way up.
    The second repetition is a little shallower and quicker."""
    fps, T = 60, 7.0
    t = np.arange(int(T * fps)) / fps
    n = len(t)
    psi0, c = -0.5, np.array([-0.3, 0.9])
    # depth 0 = standing, 1 = thighs about parallel
    dep = keys(t, [(0, 0), (0.7, 0), (1.55, 0.62), (2.05, 0.97), (2.35, 1.0), (3.15, 0.35), (3.55, 0.02),
                   (4.1, 0), (4.8, 0.6), (5.15, 0.84), (5.35, 0.85), (6.0, 0.25), (6.4, 0.0), (7, 0)])
    dep = np.clip(dep + wander(rng, t, 0.006), 0, None)
    b = Body(n)
    fwdv = heading_fwd(np.full(n, psi0))
    trans = np.zeros((n, 3)) + np.array([c[0], c[1], 0.0])
    trans += fwdv * (0.015 - 0.20 * dep ** 1.2)[:, None]            # hips travel back
    trans += heading_left(np.full(n, psi0)) * (0.006 * np.sin(2 * np.pi * 0.3 * t))[:, None]
    trans[:, 2] = 0.962 - 0.41 * dep
    b.trans = trans
    tilt = 4 + 38 * dep ** 1.1 + wander(rng, t, 0.6)
    b.set("pelvis", root_rot(psi0, wander(rng, t, 0.8, 0.05, 0.3), tilt, wander(rng, t, 0.5, 0.05, 0.3)))
    br = standing_torso(b, t, rng)
    # lumbar keeps a neutral curve (slightly flexes at depth), neck extends to look ahead
    b.set("spine1", rot_xyz(-4 + 4 * dep, wander(rng, t, 0.5), wander(rng, t, 0.5)))
    b.set("spine2", rot_xyz(1.5 + 2 * dep, 0, 0))
    b.set("spine3", rot_xyz(4 + 1 * dep, 0, 0))
    b.set("neck", rot_xyz(10 - 14 * dep, wander(rng, t, 1.0), 0))
    b.set("head", rot_xyz(-9 - 14 * dep, wander(rng, t, 1.2), 0))
    # arms: forward raise to about shoulder height, lagging the descent a little
    arm = keys(t, [(0, 0), (0.8, 0), (1.7, 0.75), (2.2, 1.0), (2.6, 1.0), (3.4, 0.2), (3.9, 0.0),
                   (4.3, 0.0), (4.9, 0.8), (5.4, 0.95), (5.7, 0.85), (6.3, 0.1), (6.8, 0), (7, 0)])
    for side, asym in (("left", 1.0), ("right", 0.95)):
        # the trunk leans ~50 deg at depth, so ~130 deg in the thorax frame is about level in the world
        elev = 10 + (118 + 4 * asym) * arm * asym + wander(rng, t, 1.0)
        azim = 10 + 70 * smooth01(arm * 3.0) + wander(rng, t, 1.5)      # swings from lateral to forward
        d_u = sph(side, elev, azim)
        d_f = bend_toward(d_u, [-SIDES[side] * 0.3, 0.25, 1.0], 15 + 10 * arm)
        b.collar(side, up=-3 + 8 * arm + br, fwd=6 + 8 * arm)
        b.arm(side, d_u, d_f, twist=-30 * arm, wrist_flex=8 - 10 * arm, wrist_dev=-4)
    feet, _ = standing_feet(t, c, psi0, half_width=0.145, toe_out=15.0)
    worst = legs_from_feet(b, feet, rng, knee_mix=0.85, fps=fps)
    hands = np.concatenate([hand_pose("left", 25 - 12 * arm, n, rng, t),
                            hand_pose("right", 27 - 12 * arm, n, rng, t)], 1)
    return "squat_a", fps, b, hands, {"clamp_max_cm": 100 * worst}


def motion_wave(rng):
    """Standing wave with the right hand, 5.5 s at 120 fps: the arm comes up to
    the side with the elbow bent, the forearm swings side to side about five
    times (~2 Hz, uneven), the head tilts a little, then the arm drops."""
    fps, T = 120, 5.5
    t = np.arange(int(T * fps)) / fps
    n = len(t)
    psi0, c = 2.6, np.array([0.9, 0.2])
    b = Body(n)
    wgt = keys(t, [(0, -0.2), (1.0, -0.45), (3.5, -0.5), (5.5, -0.1)]) + wander(rng, t, 0.08)
    trans = np.array([c[0], c[1], 0.0]) + heading_left(np.full(n, psi0)) * (0.03 * wgt)[:, None]
    trans += heading_fwd(np.full(n, psi0)) * (0.012 + wander(rng, t, 0.005, 0.1, 0.4))[:, None]
    trans[:, 2] = 0.964 - 0.005 * np.abs(wgt)
    b.trans = trans
    b.set("pelvis", root_rot(psi0, -2.0 * wgt + wander(rng, t, 0.8, 0.05, 0.3), 3.0, 3.0 * wgt))
    br = standing_torso(b, t, rng)
    up = keys(t, [(0, 0), (0.5, 0), (1.05, 0.9), (1.25, 1.0), (3.9, 1.0), (4.2, 0.85), (4.9, 0.0), (5.5, 0)])
    # waving: forearm angle in the frontal plane, irregular amplitude and rate
    f_w = 2.1 + 0.25 * np.sin(2 * np.pi * 0.4 * t)
    wph = 2 * np.pi * np.cumsum(f_w) / fps
    wamp = 24 * hold(t, 1.0, 1.4, 3.7, 4.1) * (1 + 0.2 * np.sin(2 * np.pi * 0.7 * t + 1))
    wave = wamp * np.sin(wph)
    # right arm: upper arm ~ 80 deg up, a little forward of the frontal plane
    d_u = sph("right", 12 + 70 * up + 0.15 * wave * up, 8 + 22 * up)
    vert = np.stack([np.zeros(n), np.ones(n), 0.25 * np.ones(n)], -1)
    fore_hang = bend_toward(d_u, [0.35, 0.1, 1.0], 18)
    fore_up = mv(rz(wave * D), normalize(vert))      # forearm tilts side to side in the frontal plane
    d_f = normalize((1 - up)[:, None] * fore_hang + up[:, None] * fore_up)
    d_f = bend_toward(d_u, d_f, np.degrees(np.arccos(np.clip((normalize(d_u) * d_f).sum(1), -1, 1))))
    b.collar("right", up=-2 + 9 * up + br, fwd=5 + 2 * up)
    b.collar("left", up=-3 + br, fwd=6)
    relaxed_arms(b, t, rng, abd=(10.0, 10.0), elbow=(15.0, 18.0), fwd=(3.0, 1.0))   # left arm hangs
    # the hand lags the forearm a little (wrist flexes against the swing)
    b.arm("right", d_u, d_f, twist=10 * up, wrist_flex=8 - 18 * up - 0.35 * np.roll(wave, int(0.05 * fps)),
          wrist_dev=-5)
    # look at the person being greeted, slight head tilt and a smile-nod
    b.set("neck", rot_xyz(11 - 3 * up, -4 * up + wander(rng, t, 1.0), 4 * up))
    b.set("head", rot_xyz(-9 - 2 * up + 2.5 * np.sin(2 * np.pi * 1.1 * t) * up, wander(rng, t, 1.5), 3 * up))
    # trunk leans slightly away from the raised arm
    S2 = b.R[:, IDX["spine2"]]
    b.set("spine2", S2 @ rot_xyz(0, 1.5 * up, 2.0 * up))
    feet, _ = standing_feet(t, c, psi0, half_width=0.10, toe_out=8.0)
    worst = legs_from_feet(b, feet, rng, fps=fps)
    hands = np.concatenate([hand_pose("left", 24, n, rng, t),
                            hand_pose("right", 24 - 18 * up, n, rng, t, spread=1 + 1.5 * up)], 1)
    return "wave_right", fps, b, hands, {"clamp_max_cm": 100 * worst}


def motion_gesture(rng):
    """Talking with the hands, 7 s at 60 fps: both forearms come up, beat
    gestures with open palms (right hand more active), the right hand points
    forward-right, then a shrug (shoulders up, forearms out, palms up, head
    tilt), then the arms relax."""
    fps, T = 60, 7.0
    t = np.arange(int(T * fps)) / fps
    n = len(t)
    psi0, c = -1.4, np.array([0.1, 0.3])
    b = Body(n)
    wgt = keys(t, [(0, 0.3), (2.0, 0.5), (3.2, -0.3), (5.0, -0.5), (7.0, 0.2)]) + wander(rng, t, 0.1)
    trans = np.array([c[0], c[1], 0.0]) + heading_left(np.full(n, psi0)) * (0.028 * wgt)[:, None]
    trans += heading_fwd(np.full(n, psi0)) * (0.015 + wander(rng, t, 0.006, 0.1, 0.4))[:, None]
    trans[:, 2] = 0.963 - 0.005 * np.abs(wgt)
    b.trans = trans
    b.set("pelvis", root_rot(psi0, -2.0 * wgt + wander(rng, t, 1.0, 0.05, 0.3), 3.0, 3.0 * wgt))
    br = standing_torso(b, t, rng)
    # phase weights
    expl = hold(t, 0.5, 1.2, 3.0, 3.5)
    point = hold(t, 3.0, 3.55, 4.1, 4.6)
    shrug = hold(t, 4.4, 4.9, 5.4, 6.1)
    rest = np.clip(1 - expl - point - shrug, 0, 1)
    # beats: small downward strokes of the hands, irregular timing
    beat_t = [1.35, 1.75, 2.3, 2.55, 2.95]
    beat = sum(np.exp(-0.5 * ((t - bt) / 0.07) ** 2) * a for bt, a in zip(beat_t, [1, .7, 1.1, .6, .9]))
    spread = keys(t, [(0, 0), (1.2, 0.2), (1.9, 0.7), (2.4, 0.3), (2.9, 0.8), (3.5, 0.2), (7, 0)])
    for side in ("left", "right"):
        sx = SIDES[side]
        act = 1.0 if side == "right" else 0.7
        # explaining: upper arm ~30 deg forward, forearm forward/outward, palms up-in
        ue = sph(side, 25 + 4 * beat * act, 55 - 10 * spread * act)
        fe = normalize(np.stack([np.full(n, -sx * 0.25) + sx * 0.7 * spread * act,
                                 np.full(n, 0.10) - 0.12 * beat * act, np.ones(n)], -1))
        # pointing (right): arm forward-right nearly straight at shoulder height; left half-lowered
        if side == "right":
            up_ = sph(side, 86, 60)
            fp = sph(side, 92, 66)
        else:
            up_ = sph(side, 15, 40)
            fp = bend_toward(up_, [-0.3, 0.2, 1.0], 60)
        # shrug: upper arms at the sides slightly out, forearms forward-out, palms up
        us = sph(side, 16, 30)
        fs = normalize(np.array([sx * 0.8, 0.15, 1.0]))
        # rest
        ur = sph(side, 10, 20)
        fr = bend_toward(ur, [-sx * 0.35, 0.1, 1.0], 16 if side == "left" else 20)
        wts = [expl, point, shrug, rest]
        d_u = sum(w[:, None] * u for w, u in zip(wts, [ue, up_, us, np.broadcast_to(ur, (n, 3))]))
        d_f = sum(w[:, None] * f for w, f in zip(wts, [fe, np.broadcast_to(fp, (n, 3)), np.broadcast_to(fs, (n, 3)),
                                                      np.broadcast_to(fr, (n, 3))]))
        d_u = normalize(d_u + sph(side, wander(rng, t, 2.0), 0) * 0.02)
        d_f = normalize(d_f + 0.02 * wander(rng, t, 1.0)[:, None])
        sup = 70 * expl + (10 if side == "right" else 30) * point + 80 * shrug     # palms up
        b.collar(side, up=-3 + 12 * shrug + br + 1.0 * point * (side == "right"),
                 fwd=6 + 4 * expl + 6 * point * (side == "right"))
        b.arm(side, d_u, d_f, twist=sup, wrist_flex=8 - 20 * expl - 25 * shrug - 5 * point,
              wrist_dev=-6 + 8 * expl)
    # head: nods with the beats, looks along the pointing arm, tilts in the shrug
    b.set("neck", rot_xyz(11 + 3 * beat - 4 * shrug, -10 * point + wander(rng, t, 1.5), 7 * shrug))
    b.set("head", rot_xyz(-9 + 2 * beat - 3 * shrug, -8 * point + wander(rng, t, 1.5), 6 * shrug))
    S2 = b.R[:, IDX["spine2"]]
    b.set("spine2", S2 @ rot_xyz(1.5 * expl + 2 * point, -6 * point, -2 * shrug))
    feet, _ = standing_feet(t, c, psi0, half_width=0.11, toe_out=10.0)
    worst = legs_from_feet(b, feet, rng, fps=fps)
    hands = np.concatenate([hand_pose("left", 25 - 15 * expl - 15 * shrug, n, rng, t, spread=1 + expl),
                            hand_pose("right", 27 - 17 * expl + 45 * point - 17 * shrug, n, rng, t,
                                      spread=1 + expl, index_curl=27 - 17 * expl - 25 * point - 17 * shrug)], 1)
    return "gesture_explain", fps, b, hands, {"clamp_max_cm": 100 * worst}


def motion_side_step(rng):
    """Side-stepping, 6 s at 120 fps: two step-closes to the left (lead with the
    left foot, the right foot closes), a short pause, then two step-closes
    back to the right.  Weight shifts onto the support foot before each lift;
    the feet peel off the ball and land on the ball first."""
    fps, T = 120, 6.0
    t = np.arange(int(T * fps)) / fps
    n = len(t)
    psi0 = -0.9
    L = heading_left(psi0)[:2]
    F = heading_fwd(psi0)[:2]
    c0 = np.array([1.5, -0.4])
    hw = 0.10
    # lateral coordinate (metres along body-left) of each foot's successive placements and times
    # left foot: stances with [t_on, t_off]; swing times in between
    plan_l = [(-1.0, 0.55, hw), (0.95, 1.85, hw + 0.31), (2.25, 3.95, hw + 0.60), (4.35, 5.15, hw + 0.30),
              (5.6, 7.0, hw)]
    plan_r = [(-1.0, 1.15, -hw), (1.55, 2.45, -hw + 0.30), (2.8, 3.45, -hw + 0.61), (3.85, 4.65, -hw + 0.31),
              (5.1, 7.0, -hw + 0.02)]

    def ball_pitch(t_on, t_off, land=6.0, peel=14.0):
        """Land on the ball (heel slightly up) and roll flat; peel off the ball."""
        def p(tt):
            return land * (1 - ramp(tt, t_on, t_on + 0.12)) + peel * ramp(tt, t_off - 0.22, t_off)
        return p

    feet = {}
    for side, plan in (("left", plan_l), ("right", plan_r)):
        sx = SIDES[side]
        sts = []
        for k, (a, bb, y) in enumerate(plan):
            heel = c0 + L * y - F * 0.05 + F * rng.normal(0, 0.01)
            sts.append(Stance(side, a, bb, heel, psi0 + sx * (9 + rng.normal(0, 2)) * D,
                              ball_pitch(a, bb, land=6.0 if k else 0.0, peel=14.0 if k < len(plan) - 1 else 0.0)))
        feet[side] = foot_track(t, sts, lift=0.02, lift_peak=0.45,
                                swing_pitch=lambda u, p0, p1: p0 + (p1 - p0) * smooth01(u) + 4 * np.sin(np.pi * u))
    # pelvis: moves toward the support foot, anticipating each lift
    la = feet["left"][0][:, :2] @ L
    rl = feet["right"][0][:, :2] @ L
    cl, cr = feet["left"][3], feet["right"][3]
    both = cl & cr
    wl = np.where(both, 0.5, np.where(cl, 1.0, 0.0))
    # weight moves onto the support foot a little before the other foot lifts
    shift = int(0.08 * fps)
    wl = np.concatenate([wl[shift:], np.full(shift, wl[-1])])
    wl = gauss_smooth(wl.astype(float), 0.10 * fps)
    mid = gauss_smooth(0.5 * (la + rl), 0.08 * fps)
    sep_s = gauss_smooth(la - rl, 0.08 * fps)
    # over the support foot when the feet are together, between them when wide apart
    lat_pos = mid + (wl - 0.5) * np.clip(sep_s, 0, 0.25) * 0.7
    b = Body(n)
    base = c0 + F * (0.012 + wander(rng, t, 0.005, 0.1, 0.4))[:, None]
    trans = np.zeros((n, 3))
    trans[:, :2] = base + L * (lat_pos - c0 @ L)[:, None]
    sep = np.abs(la - rl)
    # wider stance -> hips lower; single support -> slight knee bend of the support leg
    trans[:, 2] = 0.952 - 0.04 * np.clip(sep - 0.2, 0, None) - 0.005 * gauss_smooth((~both).astype(float), 0.06 * fps)
    b.trans = trans
    roll = 3.5 * (2 * wl - 1) * gauss_smooth((~both).astype(float), 0.08 * fps) + wander(rng, t, 0.5)
    b.set("pelvis", root_rot(np.full(n, psi0), wander(rng, t, 1.2, 0.05, 0.3), 4.0, -roll))
    br = standing_torso(b, t, rng)
    S1 = b.R[:, IDX["spine1"]]
    b.set("spine1", S1 @ rot_xyz(0, 0, 0.6 * roll))
    for side in ("left", "right"):
        b.collar(side, up=-3 + br, fwd=6)
    # arms a little away from the body for balance, swinging slightly with the steps
    relaxed_arms(b, t, rng, abd=(14.0, 14.0), elbow=(18.0, 20.0), fwd=(4.0, 3.0), amp=1.5)
    b.set("neck", rot_xyz(11, wander(rng, t, 2.0, 0.05, 0.3), -0.3 * roll))
    b.set("head", rot_xyz(-9 + wander(rng, t, 1.0), wander(rng, t, 2.0, 0.05, 0.3), 0))
    worst = legs_from_feet(b, feet, rng, knee_mix=0.6, fps=fps)
    hands = np.concatenate([hand_pose("left", 22, n, rng, t), hand_pose("right", 24, n, rng, t)], 1)
    return "side_step", fps, b, hands, {"clamp_max_cm": 100 * worst}


def motion_reach(rng):
    """Reaching up to a high shelf with the right hand, 5.5 s at 60 fps: the
    arm goes up and forward nearly straight, the trunk side-bends away and
    extends, the heels come up a little (rise onto the balls of the feet),
    the head looks up; the hand holds at the shelf, then comes back down."""
    fps, T = 60, 5.5
    t = np.arange(int(T * fps)) / fps
    n = len(t)
    psi0, c = 1.9, np.array([-1.0, -0.6])
    b = Body(n)
    r = keys(t, [(0, 0), (0.7, 0), (1.5, 0.8), (1.85, 1.0), (2.9, 1.0), (3.1, 0.93), (3.9, 0.2), (4.4, 0), (5.5, 0)])
    r = r + 0.01 * wander(rng, t, 1.0)
    toes = 9 * hold(t, 1.2, 1.8, 2.9, 3.5)           # heel rise, deg of foot pitch
    b.trans = np.array([c[0], c[1], 0.0]) + heading_fwd(np.full(n, psi0)) * (0.02 + 0.05 * r)[:, None] \
        + heading_left(np.full(n, psi0)) * (0.015 * r)[:, None]
    b.trans[:, 2] = 0.962 + 0.003 * r
    b.set("pelvis", root_rot(psi0, 4 * r + wander(rng, t, 0.8), 3 - 2 * r, -2 * r))
    br = standing_torso(b, t, rng)
    b.set("spine1", rot_xyz(-4 - 3 * r, 3 * r, 3 * r))
    b.set("spine2", rot_xyz(1.5 - 2 * r, 3 * r, 3 * r))
    b.set("spine3", rot_xyz(4 - 3 * r, 2 * r, 2 * r))
    b.set("neck", rot_xyz(11 - 12 * r, -3 * r, 0))
    b.set("head", rot_xyz(-9 - 18 * r + wander(rng, t, 1.0), -6 * r, 0))
    # right arm to ~150 deg elevation, forward; elbow ends nearly straight
    d_u = sph("right", 12 + 140 * r, 20 + 55 * smooth01(r * 1.5))
    d_f = bend_toward(d_u, [0.3, 0.6, 1.0], 20 - 8 * r + 30 * np.sin(np.pi * np.clip(r, 0, 1)) * (1 - r))
    b.collar("right", up=-3 + 14 * r + br, fwd=6 + 4 * r)
    b.collar("left", up=-3 + br, fwd=6)
    relaxed_arms(b, t, rng, abd=(12.0, 10.0), elbow=(15.0, 18.0), fwd=(2.0, 2.0))
    b.arm("right", d_u, d_f, twist=-20 * r, wrist_flex=8 - 25 * r, wrist_dev=-5 + 10 * r)
    pl = lambda tt: np.interp(tt, t, toes)
    feet, _ = standing_feet(t, c, psi0, half_width=0.10, toe_out=8.0, pitch_l=pl, pitch_r=pl)
    worst = legs_from_feet(b, feet, rng, fps=fps)
    hands = np.concatenate([hand_pose("left", 24, n, rng, t),
                            hand_pose("right", 24 - 14 * r + 30 * hold(t, 1.9, 2.2, 2.7, 3.0), n, rng, t)], 1)
    return "reach_up_right", fps, b, hands, {"clamp_max_cm": 100 * worst}


MOTIONS = [motion_idle, motion_walk_a, motion_walk_curve, motion_jog, motion_squat,
           motion_wave, motion_gesture, motion_side_step, motion_reach]


# --------------------------------------------------------------------------
# Capture jitter, export, checks
# --------------------------------------------------------------------------

def jitter_root(R_root, trans, fps, rng, deg=0.12, mm_=0.5):
    """Capture jitter of the pelvis (applied before the leg IK, so the legs
    absorb it the way a marker solver keeps the feet on their markers)."""
    R = R_root @ aa_to_mat(band_noise(rng, len(trans), fps, deg * D, (3,)))
    return R, trans + band_noise(rng, len(trans), fps, mm_ * 1e-3, (3,), hi_hz=5.0)


def add_jitter(b, fps, rng, deg=0.3):
    """Small band-limited rotation noise on the joints above the pelvis and
    on the toes.  The pelvis and legs got theirs before the leg IK
    (jitter_root and the ankle targets), so planted feet stay planted."""
    n = b.n
    for j in range(1, J):
        if NAMES[j].endswith(("hip", "knee", "ankle")):
            continue
        nz = band_noise(rng, n, fps, deg * D, (3,))
        b.R[:, j] = b.R[:, j] @ aa_to_mat(nz)


def foot_report(P, fps):
    """Contact-based check of the feet, independent of how they were authored.
    Per foot the lower of (ankle, foot) is the contact joint; a frame is
    planted when that joint is within 3 cm of the foot's lowest height in the
    clip and moves < 0.3 m/s horizontally.  Slide = the largest horizontal
    distance the contact joint travels from where the planted run started."""
    dt = 1.0 / fps
    out = {}
    worst = 0.0
    for side in ("left", "right"):
        ja, jf = IDX[side + "_ankle"], IDX[side + "_foot"]
        # height of each joint relative to its own planted height, then take the lower
        za, zf = P[:, ja, 2], P[:, jf, 2]
        low = np.where((zf - zf.min()) <= (za - za.min()), jf, ja)
        pos = P[np.arange(len(P)), low]
        zmin = np.minimum(za - za.min(), zf - zf.min())
        vel = np.zeros(len(P))
        vel[1:] = np.linalg.norm(np.diff(pos[:, :2], axis=0), axis=1) / dt
        planted = (zmin < 0.03) & (vel < 0.3)
        k = 0
        while k < len(P):
            if not planted[k]:
                k += 1
                continue
            e = k
            while e + 1 < len(P) and planted[e + 1] and low[e + 1] == low[k]:
                e += 1
            if e - k + 1 >= max(3, int(0.08 * fps)):
                seg = pos[k:e + 1, :2]
                worst = max(worst, float(np.linalg.norm(seg - seg[0], axis=1).max()))
            k = e + 1
    out["max_slide_cm"] = 100 * worst
    return out


def to_poses(b, hands):
    aa = mat_to_aa(b.R)                       # (n, 22, 3)
    return np.concatenate([aa.reshape(b.n, 66), hands], 1)


def check_roundtrip(b, poses):
    R2 = aa_to_mat(poses[:, :66].reshape(-1, 22, 3))
    err = np.abs(R2 - b.R).max()
    assert err < 1e-9, err


# --------------------------------------------------------------------------
# Probe cases: motion x instruction, with the intended edit
# --------------------------------------------------------------------------

INTENTS = ("raise_arm", "lower_arm", "faster", "slower", "bigger_steps", "smaller_steps",
           "turn_left", "turn_right", "squat_deeper", "squat_shallower", "lean_forward",
           "keep_arms_still", "wave_higher")

# (file stem, instruction, intent, side)
CASES = [
    ("walk_a", "walk faster", "faster", ""),
    ("walk_a", "slow the walk down", "slower", ""),
    ("walk_a", "take bigger steps", "bigger_steps", ""),
    ("walk_a", "shorter steps please, like the floor is icy", "smaller_steps", ""),
    ("walk_a", "turn left", "turn_left", ""),
    ("walk_a", "veer off to the right halfway through", "turn_right", ""),
    ("walk_a", "raise your left arm", "raise_arm", "left"),
    ("walk_a", "keep your arms still while walking", "keep_arms_still", ""),
    ("walk_a", "hunch forward a bit as you walk, like you're heading into a strong wind", "lean_forward", ""),

    ("walk_curve", "make the walk faster", "faster", ""),
    ("walk_curve", "dawdle. no rush at all", "slower", ""),
    ("walk_curve", "hang a left", "turn_left", ""),
    ("walk_curve", "turn right instead", "turn_right", ""),
    ("walk_curve", "take smaller steps", "smaller_steps", ""),
    ("walk_curve", "stretch out the stride, really reach with each foot", "bigger_steps", ""),
    ("walk_curve", "put your right hand up while you walk", "raise_arm", "right"),
    ("walk_curve", "arms glued to the sides", "keep_arms_still", ""),
    ("walk_curve", "lean forward", "lean_forward", ""),

    ("jog_a", "run faster", "faster", ""),
    ("jog_a", "pick up the pace a lot", "faster", ""),
    ("jog_a", "jog slower", "slower", ""),
    ("jog_a", "ease off into a lazy trot", "slower", ""),
    ("jog_a", "take longer strides", "bigger_steps", ""),
    ("jog_a", "quick little steps instead of long ones", "smaller_steps", ""),
    ("jog_a", "turn left while jogging", "turn_left", ""),
    ("jog_a", "curve round to your right", "turn_right", ""),
    ("jog_a", "don't pump the arms", "keep_arms_still", ""),
    ("jog_a", "lean into the run more", "lean_forward", ""),

    ("squat_a", "squat deeper", "squat_deeper", ""),
    ("squat_a", "go all the way down, butt almost to the heels", "squat_deeper", ""),
    ("squat_a", "make the squat shallower", "squat_shallower", ""),
    ("squat_a", "only dip halfway, don't go so low", "squat_shallower", ""),
    ("squat_a", "raise your right arm", "raise_arm", "right"),
    ("squat_a", "keep the left arm down by your side, don't bring it up", "lower_arm", "left"),
    ("squat_a", "don't move your arms during the squat", "keep_arms_still", ""),
    ("squat_a", "Lean your chest further forward at the bottom.", "lean_forward", ""),

    ("wave_right", "wave higher", "wave_higher", "right"),
    ("wave_right", "get that waving hand way up over your head", "wave_higher", "right"),
    ("wave_right", "lower your right arm", "lower_arm", "right"),
    ("wave_right", "wave with the hand down around chest height, not up high", "lower_arm", "right"),
    ("wave_right", "raise your left arm as well", "raise_arm", "left"),
    ("wave_right", "bow forward a little while you wave", "lean_forward", ""),

    ("gesture_explain", "raise your right arm", "raise_arm", "right"),
    ("gesture_explain", "stick the left hand up high, like answering a question", "raise_arm", "left"),
    ("gesture_explain", "lower your left arm", "lower_arm", "left"),
    ("gesture_explain", "let the right hand drop instead of pointing", "lower_arm", "right"),
    ("gesture_explain", "keep your arms still", "keep_arms_still", ""),
    ("gesture_explain", "talk without using your hands", "keep_arms_still", ""),
    ("gesture_explain", "lean in toward the person you're talking to", "lean_forward", ""),

    ("idle_stand", "raise your left arm", "raise_arm", "left"),
    ("idle_stand", "Put your right hand up like you have a question.", "raise_arm", "right"),
    ("idle_stand", "lean forward", "lean_forward", ""),
    ("idle_stand", "tip the upper body forward a touch", "lean_forward", ""),
    ("idle_stand", "stand there with arms totally still", "keep_arms_still", ""),

    ("side_step", "raise your right arm", "raise_arm", "right"),
    ("side_step", "left arm out and up while you shuffle", "raise_arm", "left"),
    ("side_step", "keep arms still", "keep_arms_still", ""),
    ("side_step", "crouch forward slightly as you step sideways", "lean_forward", ""),

    ("reach_up_right", "lower your right arm", "lower_arm", "right"),
    ("reach_up_right", "don't reach so high with the right hand, stop around shoulder level", "lower_arm", "right"),
    ("reach_up_right", "raise your left arm too", "raise_arm", "left"),
    ("reach_up_right", "lean forward while reaching", "lean_forward", ""),
]


# The first probe samples (assets/samples, scripts/make_samples.py, written
# blind to the generator by an earlier hand) with their first instructions,
# judged by the same user-grade checks.
EARLIER_CASES = [
    ("../samples/walk.npz", "walk faster", "faster", ""),
    ("../samples/walk.npz", "take bigger steps", "bigger_steps", ""),
    ("../samples/walk.npz", "raise your left arm higher", "raise_arm", "left"),
    ("../samples/walk.npz", "turn left", "turn_left", ""),
    ("../samples/squat.npz", "squat deeper", "squat_deeper", ""),
    ("../samples/squat.npz", "do a shallower squat", "squat_shallower", ""),
    ("../samples/squat.npz", "do it slower", "slower", ""),
    ("../samples/squat.npz", "keep your arms still", "keep_arms_still", ""),
]


def write_cases(out_dir, names):
    cases = [{"file": f, "instruction": i, "intent": t, "side": s} for f, i, t, s in EARLIER_CASES]
    for stem, instr, intent, side in CASES:
        assert stem in names, stem
        assert intent in INTENTS, intent
        assert side in ("left", "right", ""), side
        if intent == "wave_higher":
            assert stem.startswith("wave"), stem
        cases.append({"file": stem + ".npz", "instruction": instr, "intent": intent, "side": side})
    with open(os.path.join(out_dir, "cases.json"), "w") as f:
        json.dump({"cases": cases}, f, indent=1)
        f.write("\n")
    return cases


README_HEAD = """# Probe motions

An independent probe set for motion editing: {n} short AMASS-style motions
(`.npz`: `poses` N x 156 SMPL-H axis-angle, `trans` N x 3 metres world z-up,
`mocap_framerate`, `betas` 16 zeros, `gender` "neutral") and `cases.json`,
{nc} motion x instruction cases, each with the intended edit (`intent`, from a
fixed list) and, for arm edits, the `side`.

The motions were written independently of the project's training-data
generator: `scripts/make_probe_motions.py` builds them from hand-authored
joint-angle curves (spine, neck, head, collars, arms, wrists, fingers) and
biomechanical rules of thumb (gait phases with heel strike, foot flat, heel
off and toe off; pelvic rotation, obliquity, lateral sway and vertical bob;
thorax counter-rotation; asymmetric arm swing; speed that drifts within a
clip).  Legs are placed with a small analytic leg IK from authored foot
placements, so planted feet do not slide.  A small band-limited capture
jitter (~0.3 deg on the upper body, less on pelvis and legs) is added.  The
body is the bundled skeleton (`assets/skeleton/default.json`); the clips start
at different headings and ground positions.  Deterministic (fixed seeds):

    /usr/bin/python3 scripts/make_probe_motions.py assets/probes

regenerates every file here, this README included, and prints a per-file
check from its own forward kinematics (duration, fps, pelvis path length,
lowest foot joint, largest slide of a planted foot).

| file | fps | frames | seconds | motion |
|---|---|---|---|---|
"""


def write_readme(out_dir, rows, ncases):
    lines = [README_HEAD.format(n=len(rows), nc=ncases)]
    for name, fps, frames, doc in rows:
        text = " ".join(doc.split())
        lines.append(f"| `{name}.npz` | {fps} | {frames} | {frames / fps:.2f} | {text} |\n")
    lines.append("\nHands: small relaxed finger curls (the project reads only the first 66 "
                 "columns).  Hand-authored, not captured: the motions are plausible, not "
                 "measurements of a person.\n")
    with open(os.path.join(out_dir, "README.md"), "w") as f:
        f.write("".join(lines))


def main(argv):
    if len(argv) != 2:
        print("usage: make_probe_motions.py OUT_DIR")
        return 2
    out_dir = argv[1]
    os.makedirs(out_dir, exist_ok=True)
    print(f"{'file':22s} {'sec':>5s} {'fps':>4s} {'frames':>6s} {'path m':>7s} {'min foot z':>10s} "
          f"{'min ankle z':>11s} {'max slide cm':>12s} {'knee deg':>11s} {'KB':>5s}")
    rows = []
    for i, fn in enumerate(MOTIONS):
        rng = np.random.default_rng(1000 + i)
        name, fps, b, hands, info = fn(rng)
        add_jitter(b, fps, rng)
        poses = to_poses(b, hands)
        check_roundtrip(b, poses)
        assert np.isfinite(poses).all() and np.isfinite(b.trans).all()
        path = os.path.join(out_dir, name + ".npz")
        np.savez_compressed(path, poses=poses.astype(np.float64), trans=b.trans.astype(np.float64),
                            mocap_framerate=np.float64(fps), betas=np.zeros(16), gender=np.array("neutral"))
        # --- checks with our own FK on the file as written --------------------
        with np.load(path) as z:
            zp, ztr = z["poses"], z["trans"]
            fr = float(z["mocap_framerate"])
        assert zp.shape == (len(ztr), 156), zp.shape
        Rl = aa_to_mat(zp[:, :66].reshape(-1, 22, 3))
        _, P = fk(Rl, ztr)
        feet_j = [IDX[s] for s in ("left_ankle", "right_ankle", "left_foot", "right_foot")]
        plen = float(np.linalg.norm(np.diff(ztr[:, :2], axis=0), axis=1).sum())
        rep = foot_report(P, fr)
        knee = np.degrees(np.linalg.norm(zp[:, 12:18].reshape(-1, 2, 3), axis=2))
        dur = len(P) / fr
        assert 3.0 <= dur <= 9.0, dur
        assert P[:, feet_j, 2].min() > -0.005, "foot below the floor"
        print(f"{name + '.npz':22s} {dur:5.2f} {fr:4.0f} {len(P):6d} {plen:7.2f} "
              f"{P[:, feet_j, 2].min():10.3f} {P[:, feet_j[:2], 2].min():11.3f} {rep['max_slide_cm']:12.2f} "
              f"{knee.min():5.1f}-{knee.max():5.1f} {os.path.getsize(path) / 1024:5.0f}")
        rows.append((name, fps, len(P), fn.__doc__))
    cases = write_cases(out_dir, {r[0] for r in rows})
    write_readme(out_dir, rows, len(cases))
    counts = {}
    for c in cases:
        counts[c["intent"]] = counts.get(c["intent"], 0) + 1
    print(f"cases.json: {len(cases)} cases; " + ", ".join(f"{k} {counts.get(k, 0)}" for k in INTENTS))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
