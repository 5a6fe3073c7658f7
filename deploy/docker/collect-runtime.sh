#!/usr/bin/env bash
# Runs in the Dockerfile's build stage: stages what the runtime stage copies,
# under $OUT (a root file system overlay):
#   $OUT/opt/motionedit/bin/{motionedit-server,motionedit,entrypoint}
#   $OUT/opt/motionedit/lib/         every shared library the two binaries load
#                                    (ldd's resolved files, glibc excepted)
#   $OUT/opt/motionedit/python/      CUDA variant only: torch/lib and the nvidia
#                                    wheels' libraries (loaded with dlopen, so ldd
#                                    does not list them all)
#   $OUT/opt/motionedit/share/motionedit/{models,samples}
#   $OUT/opt/motionedit/etc/         runtime-libs.tsv (soname, file, Debian package), variant
#   $OUT/etc/ld.so.conf.d/motionedit.conf
# Usage: collect-runtime.sh PREFIX OUT VARIANT [TORCH_SITE]
# PREFIX: the `cmake --install` prefix; TORCH_SITE: the site-packages folder
# holding torch (CUDA variant).
set -euo pipefail
prefix=$1 out=$2 variant=$3 site=${4:-}
dest=$out/opt/motionedit
mkdir -p "$dest/bin" "$dest/lib" "$dest/etc" "$dest/share/motionedit/models/default" "$out/etc/ld.so.conf.d"

bins=(motionedit-server motionedit)
for b in "${bins[@]}"; do install -m 0755 "$prefix/bin/$b" "$dest/bin/$b"; done
install -m 0755 "$(dirname "$0")/entrypoint.sh" "$dest/bin/entrypoint"
# The bundled model and samples (install() skips them when absent: the model may
# still be training; then models/default stays empty and a model is mounted).
[ -d "$prefix/share/motionedit/models" ] && cp -a "$prefix/share/motionedit/models/." "$dest/share/motionedit/models/"
[ -d "$prefix/share/motionedit/samples" ] && cp -a "$prefix/share/motionedit/samples" "$dest/share/motionedit/"
echo "$variant" > "$dest/etc/variant"

conf=("/opt/motionedit/lib")
if [ "$variant" = cuda ]; then
  [ -n "$site" ] && [ -d "$site/torch/lib" ] || { echo "collect-runtime: no torch/lib under '$site'" >&2; exit 1; }
  mkdir -p "$dest/python/torch"
  cp -a "$site/torch/lib" "$dest/python/torch/"
  conf+=("/opt/motionedit/python/torch/lib")
  if [ -d "$site/nvidia" ]; then
    cp -a "$site/nvidia" "$dest/python/"
    while IFS= read -r d; do conf+=("${d#"$out"}"); done < <(find "$dest/python/nvidia" -mindepth 2 -maxdepth 2 -type d -name lib | sort)
  fi
fi
printf '%s\n' "${conf[@]}" > "$out/etc/ld.so.conf.d/motionedit.conf"
# ldd finds the staged CUDA LibTorch where the runtime will (the installed
# binaries carry no RUNPATH).
staged=()
for d in "${conf[@]:1}"; do staged+=("$out$d"); done
if [ ${#staged[@]} -gt 0 ]; then
  LD_LIBRARY_PATH=$(IFS=:; echo "${staged[*]}")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
  export LD_LIBRARY_PATH
fi

# The owning Debian package of a file ("" if none): dpkg's database may name the
# /lib or the /usr/lib spelling of a merged-/usr path.
owner() {
  local p
  for p in "$1" "$(readlink -f "$1")" "${1#/usr}" "/usr${1}"; do
    dpkg-query -S "$p" 2>/dev/null | head -1 | cut -d: -f1 && return 0
  done
  echo ""
}

declare -A seen=()
missing=0
: > "$dest/etc/runtime-libs.tsv"
for b in "${bins[@]}"; do
  while IFS= read -r line; do
    # "libfoo.so.1 => /usr/lib/x86_64-linux-gnu/libfoo.so.1 (0x...)" or "... => not found"
    [[ $line == *"=>"* ]] || continue
    name=$(awk '{print $1}' <<<"$line")
    path=$(awk '{print $3}' <<<"$line")
    if [ "$path" = "not" ]; then
      case $name in
        libcuda.so.*|libnvidia-ml.so.*) continue ;;  # the driver's: the NVIDIA container runtime mounts them
      esac
      echo "collect-runtime: $b needs $name, which is not found" >&2
      missing=1
      continue
    fi
    [ -n "${seen[$name]:-}" ] && continue
    seen[$name]=1
    pkg=$(owner "$path")
    # glibc comes from the runtime base image (same Debian release); never copy it.
    [ "$pkg" = libc6 ] && continue
    # Already staged with the CUDA LibTorch (loaded from there through ld.so.conf).
    case $(readlink -f "$path") in "$dest"/python/*) continue ;; esac
    cp -L "$path" "$dest/lib/$name"
    printf '%s\t%s\t%s\n' "$name" "$(readlink -f "$path")" "${pkg:-(none)}" >> "$dest/etc/runtime-libs.tsv"
  done < <(ldd "$dest/bin/$b")
done
[ "$missing" = 0 ] || exit 1
echo "collect-runtime: $(wc -l < "$dest/etc/runtime-libs.tsv") libraries from $(cut -f3 "$dest/etc/runtime-libs.tsv" | sort -u | wc -l) packages, $(du -sh "$dest/lib" | cut -f1)"
