# syntax=docker/dockerfile:1
# motionedit-server container image (docs/deploy.md).
#
# CPU (the default; Debian 12's LibTorch):
#   docker build -t motionedit:cpu .
# CUDA (a CUDA LibTorch taken from a PyTorch image; needs BuildKit, the
# default builder of Docker >= 23, so that the CPU build never pulls it):
#   docker build -t motionedit:cuda --build-arg VARIANT=cuda \
#     --build-arg TORCH_IMAGE=pytorch/pytorch:2.7.1-cuda12.8-cudnn9-devel .
#
# Stages: build-base (Debian 12 + scripts/packages.txt) -> build-cpu | build-cuda
# -> build (CMake, install, stage the runtime files) -> runtime (debian:12-slim).
ARG VARIANT=cpu
ARG BASE_IMAGE=debian:12
ARG RUNTIME_IMAGE=debian:12-slim
ARG TORCH_IMAGE=pytorch/pytorch:2.7.1-cuda12.8-cudnn9-devel

# ---- the CUDA LibTorch (only pulled when VARIANT=cuda) ----
FROM ${TORCH_IMAGE} AS torch-cuda

# ---- build tools and libraries: exactly scripts/packages.txt, up to its dev-only marker ----
FROM ${BASE_IMAGE} AS build-base
ENV DEBIAN_FRONTEND=noninteractive
COPY scripts/packages.txt /tmp/packages.txt
RUN apt-get update \
 && sed -e '/^# --- dev-only ---/,$d' -e 's/#.*//' -e '/^[[:space:]]*$/d' /tmp/packages.txt \
    | xargs apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*

FROM build-base AS build-cpu
ENV CMAKE_EXTRA_ARGS=""

# The CUDA toolkit (nvcc, headers: find_package(Torch) needs them) and a conda
# Python with torch, from the PyTorch devel image. Its torch must use the C++11
# ABI like Debian's gRPC and abseil: wheels of torch >= 2.7 do.
FROM build-base AS build-cuda
COPY --from=torch-cuda /opt/conda /opt/conda
COPY --from=torch-cuda /usr/local/cuda /usr/local/cuda
ENV PATH=/usr/local/cuda/bin:$PATH CUDACXX=/usr/local/cuda/bin/nvcc
RUN /opt/conda/bin/python3 -c 'import torch, sys; \
print("torch", torch.__version__, "cuda", torch.version.cuda, "cxx11 abi", torch.compiled_with_cxx11_abi()); \
sys.exit(0 if torch.compiled_with_cxx11_abi() else "this torch uses the pre-C++11 ABI: pick torch >= 2.7")'
ENV CMAKE_EXTRA_ARGS="-DMOTIONEDIT_CUDA=ON"

# ---- configure, build, install (the commands CI uses), stage the runtime files ----
FROM build-${VARIANT} AS build
ARG VARIANT
ARG JOBS=
WORKDIR /src
COPY . /src
# motionedit-train is built too: install() installs it beside the server (the
# runtime stage leaves it out).
RUN --mount=type=cache,target=/root/.cache/ccache \
    set -e; \
    extra="$CMAKE_EXTRA_ARGS"; site=""; \
    if [ "$VARIANT" = cuda ]; then \
      extra="$extra -DCMAKE_PREFIX_PATH=$(/opt/conda/bin/python3 -c 'import torch; print(torch.utils.cmake_prefix_path)')"; \
      site="$(/opt/conda/bin/python3 -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"; \
    fi; \
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DMOTIONEDIT_BUILD_TESTS=OFF -DMOTIONEDIT_BUILD_BENCHES=OFF $extra; \
    cmake --build build ${JOBS:+-j $JOBS} --target motionedit-server motionedit motionedit-train; \
    cmake --install build --prefix /opt/motionedit; \
    deploy/docker/collect-runtime.sh /opt/motionedit /runtime "$VARIANT" "$site"

# ---- runtime: the two binaries, the libraries they load, the bundled model ----
FROM ${RUNTIME_IMAGE} AS runtime
COPY --from=build /runtime/ /
# Libraries the base image already has (same Debian release) are used from
# there; then register /opt/motionedit/lib with the dynamic loader.
RUN set -e; \
    for f in /opt/motionedit/lib/*; do \
      n=$(basename "$f"); \
      if ls /usr/lib/*-linux-gnu/"$n" >/dev/null 2>&1; then rm "$f"; fi; \
    done; \
    ldconfig; \
    groupadd --system --gid 10001 motionedit; \
    useradd --system --uid 10001 --gid 10001 --no-create-home --home-dir /nonexistent \
      --shell /usr/sbin/nologin motionedit; \
    mkdir -p /models; \
    if ldd /opt/motionedit/bin/motionedit-server /opt/motionedit/bin/motionedit | grep 'not found' | grep -v 'libcuda\.so'; then \
      echo "runtime: unresolved libraries" >&2; exit 1; \
    fi; \
    /opt/motionedit/bin/motionedit --help >/dev/null
ENV PATH=/opt/motionedit/bin:$PATH \
    MOTIONEDIT_LISTEN=0.0.0.0:50051 \
    MOTIONEDIT_METRICS_LISTEN=0.0.0.0:9464 \
    MOTIONEDIT_MODEL=/opt/motionedit/share/motionedit/models/default \
    NVIDIA_DRIVER_CAPABILITIES=compute,utility
# A model of your own: mount its checkpoint folder at /models (read-only is
# enough) and set MOTIONEDIT_MODEL=/models.
# Safe by default: gRPC on every interface needs TLS (MOTIONEDIT_TLS_CERT and
# MOTIONEDIT_TLS_KEY, e.g. from a mounted Secret) or an explicit
# MOTIONEDIT_ALLOW_INSECURE=true where the network is trusted (docs/deploy.md).
USER 10001:10001
WORKDIR /tmp
EXPOSE 50051 9464
HEALTHCHECK --interval=10s --timeout=5s --start-period=120s --retries=3 \
  CMD motionedit health --server 127.0.0.1:50051 --timeout 3
ENTRYPOINT ["/opt/motionedit/bin/entrypoint"]
