#!/bin/sh
# The image's entrypoint. With no arguments, or options first, it runs
# motionedit-server (every flag also read from MOTIONEDIT_<FLAG>, docs/api.md);
# any other first argument is run as a command, e.g.
#   docker run --rm IMAGE motionedit info --server host:50051
set -eu
variant=$(cat /opt/motionedit/etc/variant 2>/dev/null || echo cpu)
# The CUDA image serves on the GPU unless told otherwise.
if [ -z "${MOTIONEDIT_DEVICE:-}" ] && [ "$variant" = cuda ]; then
  export MOTIONEDIT_DEVICE=cuda
fi
case "${1:-}" in
  ""|-*)
    model=${MOTIONEDIT_MODEL:-/opt/motionedit/share/motionedit/models/default}
    case " $* " in *" --model"*) model="" ;; esac
    if [ -n "$model" ] && [ ! -f "$model/config.json" ]; then
      echo "entrypoint: no model at $model (no config.json): mount a checkpoint folder, e.g." >&2
      echo "  docker run -v /path/to/checkpoint:/models:ro -e MOTIONEDIT_MODEL=/models ..." >&2
      exit 1
    fi
    exec motionedit-server "$@"
    ;;
  *)
    exec "$@"
    ;;
esac
