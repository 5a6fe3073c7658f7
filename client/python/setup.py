"""Builds the motionedit package with its generated gRPC stubs (pyproject.toml
holds the metadata). The stubs of ../../proto/motionedit/v1/motionedit.proto
land in motionedit/v1/; our default skeleton (../../assets/skeleton) in
motionedit/default_skeleton.json; grpc.health.v1's in motionedit/_health/ when
grpc-proto's health.proto is found (Debian: /usr/share/grpc-proto), otherwise
the client uses the grpcio-health-checking package."""

import os
import shutil
import subprocess
import tempfile

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
PROTO_ROOT = os.environ.get("MOTIONEDIT_PROTO_ROOT", os.path.join(HERE, "..", "..", "proto"))
SKELETON = os.environ.get("MOTIONEDIT_SKELETON", os.path.join(HERE, "..", "..", "assets", "skeleton", "default.json"))
HEALTH_PROTO = os.environ.get("MOTIONEDIT_HEALTH_PROTO", "/usr/share/grpc-proto/grpc/health/v1/health.proto")


def protoc(root, proto, out):
    args = [f"--proto_path={root}", f"--python_out={out}", f"--grpc_python_out={out}", proto]
    try:
        from grpc_tools import protoc as tools  # pip's grpcio-tools
        import importlib.resources
        includes = str(importlib.resources.files("grpc_tools") / "_proto")
        if tools.main(["protoc", f"--proto_path={includes}", *args]) != 0:
            raise RuntimeError(f"grpc_tools.protoc failed on {proto}")
        return
    except ImportError:
        pass
    plugin = shutil.which("grpc_python_plugin")
    if not shutil.which("protoc") or not plugin:
        raise RuntimeError("generating the gRPC stubs needs grpcio-tools, or protoc and grpc_python_plugin on PATH")
    subprocess.run(["protoc", f"--plugin=protoc-gen-grpc_python={plugin}", *args], check=True)


class BuildWithStubs(build_py):
    def run(self):
        super().run()
        proto = os.path.join(PROTO_ROOT, "motionedit", "v1", "motionedit.proto")
        if not os.path.isfile(proto):
            raise RuntimeError(f"{proto} not found: build from a checkout, or set MOTIONEDIT_PROTO_ROOT")
        protoc(PROTO_ROOT, "motionedit/v1/motionedit.proto", self.build_lib)
        if not os.path.isfile(SKELETON):
            raise RuntimeError(f"{SKELETON} not found: build from a checkout, or set MOTIONEDIT_SKELETON")
        shutil.copy(SKELETON, os.path.join(self.build_lib, "motionedit", "default_skeleton.json"))
        if os.path.isfile(HEALTH_PROTO):
            with tempfile.TemporaryDirectory() as staging:
                os.makedirs(os.path.join(staging, "motionedit", "_health"))
                shutil.copy(HEALTH_PROTO, os.path.join(staging, "motionedit", "_health", "health.proto"))
                protoc(staging, "motionedit/_health/health.proto", self.build_lib)


setup(cmdclass={"build_py": BuildWithStubs})
