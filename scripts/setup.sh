#!/usr/bin/env bash
# Installs the Debian packages hindsight needs (only those missing) and
# configures + builds one CMake preset. Usage:
#   scripts/setup.sh [preset [--target T ...] [extra-package ...]]
# (preset "default", "asan" for the sanitizer build, or "fuzz" for the
# libFuzzer targets, which need the extra packages clang libclang-rt-14-dev;
# --target builds only
# those targets, e.g. hindsight for a job that runs the CLI alone, instead of
# everything; extra packages are installed too when missing, e.g. chromium
# for the browser test). Runs as root on a fresh Debian 12 machine; needs no
# other set-up.
set -euo pipefail
preset="${1:-default}"
shift || true
targets=()
extra=()
while (($#)); do
  if [[ "$1" == --target ]]; then
    (($# >= 2)) || { echo "setup: --target needs a target name" >&2; exit 2; }
    targets+=(--target "$2")
    shift 2
  else
    extra+=("$1")
    shift
  fi
done
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

packages=(g++ make cmake ninja-build ccache pkg-config
          libfmt-dev nlohmann-json3-dev libcli11-dev libsqlite3-dev
          libgtest-dev libgmock-dev libbenchmark-dev
          libtorch-dev libopenblas0-pthread
          pybind11-dev python3-dev python3-numpy python3-pytest python3-venv python3-setuptools
          python3-wheel python3-pip
          libopenmpi-dev openmpi-bin ${extra[@]+"${extra[@]}"})
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "setup: run as root to install: ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cd "$repo"
# ccache needs a writable cache directory even where HOME is unset.
if [[ -z "${HOME:-}" && -z "${CCACHE_DIR:-}" ]]; then export CCACHE_DIR="$repo/build/.ccache"; fi
# Paths relative to the checkout in ccache's keys, so that another clone of
# the repository (CI's fresh clone) reuses what this one compiled.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$repo}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-true}"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)" ${targets[@]+"${targets[@]}"}
# `import hindsight` for Debian's /usr/bin/python3 (docs/python.md): the package
# into its platlib, /usr/local/lib/python3.11/dist-packages (as root, like the
# packages above), whenever the default preset has built it.
if [[ "$preset" == default ]] && compgen -G "build/default/python/hindsight/_hindsight*.so" >/dev/null; then
  if [[ $(id -u) -eq 0 ]]; then cmake --install build/default --component python >/dev/null
  elif command -v sudo >/dev/null; then sudo cmake --install build/default --component python >/dev/null
  else echo "setup: not root: use PYTHONPATH=$repo/build/default/python for import hindsight (docs/python.md)" >&2
  fi
fi
