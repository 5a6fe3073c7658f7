"""motionedit.Client: the Python client of the motionedit gRPC service (docs/python.md).

Every call retries with jittered exponential backoff on UNAVAILABLE only (a
server that is loading, draining or unreachable), never after an edit was
accepted; calls without a timeout get the defaults (an edit 600 s, other calls
10 s); keepalive pings close a half-open connection instead of hanging on it.

Thread-safety: a Client may be shared by many threads (gRPC channels are
thread-safe); callbacks run on the thread that called edit(). The Client owns
its channel: close() it, or use it as a context manager.
"""

import collections
import json
import random
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import grpc
import numpy as np

try:  # generated at build time from grpc-proto (CMake, setup.py) ...
    from ._health import health_pb2, health_pb2_grpc
except ImportError:  # ... or pip's grpcio-health-checking
    from grpc_health.v1 import health_pb2, health_pb2_grpc
from ._skeleton import NUM_JOINTS, POSE_COLUMNS, FEATURE_DIMS
from ._source import SourceError, load_source, save_npz
from .v1 import motionedit_pb2 as pb
from .v1 import motionedit_pb2_grpc as pb_grpc

EDIT_TIMEOUT_S = 600.0
UNARY_TIMEOUT_S = 10.0
_MAX_MESSAGE_BYTES = 64 << 20


class EditError(Exception):
    """A call that failed: `code` is the gRPC status name ("INVALID_ARGUMENT",
    "UNAVAILABLE", ...), `details` the server's (or the client's) message."""

    def __init__(self, code, details):
        super().__init__(f"{code}: {details}")
        self.code = code
        self.details = details


def _from_rpc(error):
    code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
    details = error.details() if hasattr(error, "details") else str(error)
    return EditError(code.name, details or "")


class Limits:
    """The server's limits (ModelInfo.limits). A plain value."""

    FIELDS = ("max_frames", "max_steps", "max_instruction_bytes", "max_active", "max_queue", "max_message_bytes")

    def __init__(self, msg):
        for name in self.FIELDS:
            setattr(self, name, getattr(msg, name))

    def __repr__(self):
        return f"Limits({', '.join(f'{k}={v}' for k, v in vars(self).items())})"


class ModelInfo:
    """The loaded model, its limits and defaults (GetModelInfo). A plain value;
    `config` is `config_json` parsed."""

    FIELDS = ("name", "architecture", "config_json", "fps", "default_sampler", "device", "batching", "checkpoint",
              "guidance_text", "guidance_motion")

    def __init__(self, msg):
        for name in self.FIELDS:
            setattr(self, name, getattr(msg, name))
        self.config = json.loads(msg.config_json) if msg.config_json else {}
        self.limits = Limits(msg.limits)
        self.samplers = list(msg.samplers)

    def __repr__(self):
        return f"ModelInfo(name={self.name!r}, architecture={self.architecture!r}, fps={self.fps:g}, device={self.device!r})"


class SourceDistance:
    """How far the source lies from the model's training data (docs/api.md):
    `overall`, per-group `groups`, the `worst_group` and its `worst` value, and
    the documented `warn_above` threshold; `far` is worst > warn_above."""

    def __init__(self, msg):
        self.overall = msg.overall
        self.groups = dict(msg.groups)
        self.worst_group = msg.worst_group
        self.worst = msg.worst
        self.warn_above = msg.warn_above

    @property
    def far(self):
        return self.warn_above > 0 and self.worst > self.warn_above


class EditResult:
    """An edited motion as numpy arrays: `poses` (N x 66 axis-angle), `trans`
    (N x 3, metres, z up), `joints` (N x 22 x 3 world positions) at `fps` (the
    source's unless output_fps asked otherwise); `joint_change` (21 body joints,
    0 = unchanged), `frame_similarity` (per source frame), `features` (model
    frames x 207 at the model's rate), `request_id`, `steps`, timings and
    `source_distance`. A plain value."""

    def __init__(self, msg):
        m = msg.motion
        n = m.num_frames
        self.request_id = msg.request_id
        self.fps = m.fps
        self.poses = np.array(m.poses, dtype=np.float32).reshape(n, POSE_COLUMNS)
        self.trans = np.array(m.trans, dtype=np.float32).reshape(n, 3)
        self.joints = np.array(msg.joints, dtype=np.float32).reshape(n, NUM_JOINTS, 3)
        self.joint_change = np.array(msg.joint_change, dtype=np.float32)
        self.frame_similarity = np.array(msg.frame_similarity, dtype=np.float32)
        self.features = np.array(msg.features, dtype=np.float32).reshape(-1, FEATURE_DIMS)
        self.steps = msg.steps
        self.queue_seconds = msg.queue_seconds
        self.total_seconds = msg.total_seconds
        self.source_distance = SourceDistance(msg.source_distance)

    @property
    def num_frames(self):
        return len(self.poses)

    def save_npz(self, path):
        """Writes an AMASS-style .npz: poses, trans, mocap_framerate, joints,
        plus joint_change and frame_similarity."""
        save_npz(path, self.poses, self.trans, self.fps, joints=self.joints,
                 joint_change=self.joint_change, frame_similarity=self.frame_similarity)

    def save_bvh(self, path):
        """Writes the edit as a BVH of our skeleton (as `motionedit convert` does)."""
        from ._bvh import write_bvh
        write_bvh(path, self.poses, self.trans, self.fps)

    def __repr__(self):
        return f"EditResult(request_id={self.request_id!r}, frames={self.num_frames}, fps={self.fps:g}, steps={self.steps})"


def _uint(value, name, bits=32):
    if value is None:
        return 0
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise EditError("INVALID_ARGUMENT", f"{name} must be an integer, got {value!r}")
    if not 0 <= int(value) < (1 << bits):
        raise EditError("INVALID_ARGUMENT", f"{name} must be in [0, 2^{bits}), got {value}")
    return int(value)


def _number(value, name):
    if value is None:
        return 0.0
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise EditError("INVALID_ARGUMENT", f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v):
        raise EditError("INVALID_ARGUMENT", f"{name} must be finite, got {value!r}")
    return v


def _indices(values, name):
    if values is None:
        return []
    try:
        return [_uint(v, f"{name}[{i}]", 31) for i, v in enumerate(values)]
    except TypeError:
        raise EditError("INVALID_ARGUMENT", f"{name} must be a list of integers") from None


class Client:
    """A connection to a motionedit server.

    address: "host:port" (or any gRPC target, e.g. dns:///svc:50051).
    token:   a bearer token, sent as "authorization: Bearer <token>".
    tls_ca:  TLS: a path to the CA bundle (PEM) that signed the server's
             certificate, or True for the system roots; None = plain text.
    timeout: seconds for every call that gives none (None = edit 600 s,
             info/health 10 s).
    """

    def __init__(self, address, token=None, tls_ca=None, timeout=None, max_attempts=4,
                 initial_backoff=0.2, max_backoff=5.0, backoff_jitter=0.2,
                 keepalive_time=30.0, keepalive_timeout=10.0):
        options = [
            ("grpc.max_send_message_length", _MAX_MESSAGE_BYTES),
            ("grpc.max_receive_message_length", _MAX_MESSAGE_BYTES),
        ]
        if keepalive_time:
            options += [("grpc.keepalive_time_ms", int(keepalive_time * 1000)),
                        ("grpc.keepalive_timeout_ms", int(keepalive_timeout * 1000))]
        if tls_ca is None or tls_ca is False:
            self._channel = grpc.insecure_channel(address, options=options)
        else:
            roots = None
            if tls_ca is not True:
                try:
                    with open(tls_ca, "rb") as f:
                        roots = f.read()
                except OSError as e:
                    raise EditError("INVALID_ARGUMENT", f"tls_ca {tls_ca}: cannot read: {e.strerror}") from None
            self._channel = grpc.secure_channel(address, grpc.ssl_channel_credentials(roots), options=options)
        self._metadata = (("authorization", f"Bearer {token}"),) if token else None
        self._timeout = timeout
        self._max_attempts = max(1, int(max_attempts))
        self._initial_backoff, self._max_backoff, self._jitter = initial_backoff, max_backoff, backoff_jitter
        self._closed = threading.Event()  # close() ends backoff waits at once
        self._stub = pb_grpc.MotionEditorStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)

    def close(self):
        self._closed.set()
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _deadline(self, default):
        return time.monotonic() + (self._timeout if self._timeout is not None else default)

    def _retrying(self, deadline, attempt):
        """Runs attempt(timeout) until it returns, fails with another code than
        UNAVAILABLE, raises a non-retryable error, or the tries or the time run out."""
        wait = self._initial_backoff
        for n in range(1, self._max_attempts + 1):
            left = deadline - time.monotonic()
            if left <= 0:
                raise EditError("DEADLINE_EXCEEDED", "the call's timeout passed before it could run")
            try:
                return attempt(left)
            except grpc.RpcError as e:
                if e.code() != grpc.StatusCode.UNAVAILABLE or n == self._max_attempts:
                    raise _from_rpc(e) from None
                pause = wait * random.uniform(1 - self._jitter, 1 + self._jitter)
                if time.monotonic() + pause >= deadline:
                    raise _from_rpc(e) from None
                if self._closed.wait(pause):
                    raise EditError("CANCELLED", "the client was closed") from None
                wait = min(wait * 2, self._max_backoff)

    def info(self):
        """The loaded model, its limits and defaults, as a ModelInfo."""
        msg = self._retrying(self._deadline(UNARY_TIMEOUT_S), lambda t: self._stub.GetModelInfo(
            pb.GetModelInfoRequest(), timeout=t, metadata=self._metadata))
        return ModelInfo(msg)

    def health(self, service=""):
        """The server's health: "SERVING", "NOT_SERVING" (loading, draining or
        a hung engine) or "SERVICE_UNKNOWN"; raises EditError when unreachable."""
        def check(t):
            try:
                return self._health.Check(health_pb2.HealthCheckRequest(service=service), timeout=t,
                                          metadata=self._metadata)
            except grpc.RpcError as e:
                if e.code() == grpc.StatusCode.NOT_FOUND:  # an unknown service name
                    return health_pb2.HealthCheckResponse(status=health_pb2.HealthCheckResponse.SERVICE_UNKNOWN)
                raise
        reply = self._retrying(self._deadline(UNARY_TIMEOUT_S), check)
        return health_pb2.HealthCheckResponse.ServingStatus.Name(reply.status)

    def edit(self, source, instruction, sampler=None, steps=None, seed=None, guidance_text=None,
             guidance_motion=None, strength=None, locked_joints=None, locked_frames=None,
             target_frames=None, on_progress=None, request_id=None, output_fps=None, on_queued=None,
             joint_map=None):
        """Edits `source` (a path to .npz/.npy/.bvh, or a dict with poses, trans,
        mocap_framerate) as `instruction` says and returns an EditResult.

        on_progress(step, total) is called as the progress streams (coalesced
        when the reader is slow); an exception raised in it cancels the edit on
        the server and propagates. on_queued(position) is told the queue
        position first. None leaves an option to the server's default.
        joint_map: for a .bvh of a rig whose joint names are not recognised.
        Raises EditError with the gRPC code on failure (INVALID_ARGUMENT naming
        the field, RESOURCE_EXHAUSTED when the queue is full, ...)."""
        request = self._request(source, instruction, sampler, steps, seed, guidance_text, guidance_motion,
                                strength, locked_joints, locked_frames, target_frames, request_id, output_fps,
                                joint_map)

        def attempt(timeout):
            call = self._stub.Edit(request, timeout=timeout, metadata=self._metadata)
            started = False
            try:
                for event in call:
                    started = True
                    kind = event.WhichOneof("event")
                    if kind == "queued" and on_queued:
                        on_queued(event.queued.position)
                    elif kind == "progress" and on_progress:
                        on_progress(event.progress.step, event.progress.total_steps)
                    elif kind == "result":
                        return EditResult(event.result)
            except grpc.RpcError as e:
                if started:  # never retry an accepted edit
                    raise _from_rpc(e) from None
                raise
            except BaseException:
                call.cancel()  # a callback raised (or the caller was interrupted): free the slot
                raise
            raise EditError("INTERNAL", "the server ended the edit's stream without a result")

        return self._retrying(self._deadline(EDIT_TIMEOUT_S), attempt)

    def _request(self, source, instruction, sampler, steps, seed, guidance_text, guidance_motion, strength,
                 locked_joints, locked_frames, target_frames, request_id, output_fps, joint_map=None):
        if not isinstance(instruction, str):
            raise EditError("INVALID_ARGUMENT", f"instruction must be a string, got {type(instruction).__name__}")
        if sampler is not None and not isinstance(sampler, str):
            raise EditError("INVALID_ARGUMENT", f"sampler must be a string, got {sampler!r}")
        try:
            src = load_source(source, joint_map)
        except SourceError as e:
            raise EditError("INVALID_ARGUMENT", str(e)) from None
        r = pb.EditRequest(request_id=request_id or "", instruction=instruction)
        src.fill(r.source)
        r.sampling.sampler = sampler or ""
        r.sampling.steps = _uint(steps, "steps", 31)
        r.sampling.seed = _uint(seed, "seed", 64)
        r.sampling.guidance_text = _number(guidance_text, "guidance_text")
        r.sampling.guidance_motion = _number(guidance_motion, "guidance_motion")
        r.controls.strength = _number(strength, "strength")
        r.controls.locked_joints.extend(_indices(locked_joints, "locked_joints"))
        r.controls.locked_frames.extend(_indices(locked_frames, "locked_frames"))
        r.target_frames = _uint(target_frames, "target_frames", 31)
        r.output_fps = _number(output_fps, "output_fps")
        return r

    def edit_many(self, items, concurrency=8):
        """Runs many edits, `concurrency` at a time, and yields their outcomes
        in input order: an EditResult, or the EditError that item failed with
        (yielded, not raised, so one bad item does not stop the rest). Each item
        is a dict of edit()'s keyword arguments or a (source, instruction) tuple.
        Items are read lazily; closing the iterator cancels what has not started."""
        if concurrency < 1:
            raise ValueError("concurrency must be >= 1")

        def run(item):
            try:
                return self.edit(**item) if isinstance(item, dict) else self.edit(*item)
            except EditError as e:
                return e

        pool = ThreadPoolExecutor(max_workers=concurrency, thread_name_prefix="motionedit-edit")
        window = collections.deque()
        try:
            for item in items:
                window.append(pool.submit(run, item))
                if len(window) >= concurrency:
                    yield window.popleft().result()
            while window:
                yield window.popleft().result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
