#!/usr/bin/env bash
# Shared set-up for scripts/demo and scripts/test (and .ci/run):
#   1. installs the Debian packages of packaging/debian-packages.txt that are missing,
#   2. configures the build folder (default: build/) and builds the given targets (default:
#      everything).
# Usage: scripts/setup.sh [TARGET ...]
# Environment: BORESIGHT_BUILD_DIR (build folder), BORESIGHT_GUI=OFF (configure without the
#              desktop app; only when set, so scripts/demo and scripts/test share one
#              configuration and never undo each other's), BORESIGHT_JOBS (parallel build jobs;
#              default: number of cores), BORESIGHT_SETUP_ONLY_PACKAGES=1 (step 1 only).
set -euo pipefail

repo_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BORESIGHT_BUILD_DIR:-$repo_dir/build}"
gui="${BORESIGHT_GUI:-}"
jobs="${BORESIGHT_JOBS:-$(nproc)}"

required_packages() {
  sed -e 's/#.*//' -e 's/[[:space:]]//g' "$repo_dir/packaging/debian-packages.txt" | grep -v '^$'
}

install_missing_packages() {
  local missing=()
  local pkg
  while read -r pkg; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg")
    fi
  done < <(required_packages)
  if [ ${#missing[@]} -eq 0 ]; then
    return
  fi
  echo "boresight: installing ${#missing[@]} Debian packages: ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null; then
      sudo=(sudo)
    else
      echo "boresight: please install as root: apt-get install ${missing[*]}" >&2
      exit 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -q
  "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
}

configure_and_build() {
  local args=(-S "$repo_dir" -B "$build_dir")
  if [ ! -f "$build_dir/CMakeCache.txt" ]; then
    args+=(-G Ninja -DCMAKE_BUILD_TYPE=Release)
  fi
  # The GUI option is passed only when asked for: an existing build keeps its configuration.
  if [ -n "$gui" ]; then
    args+=(-DBORESIGHT_BUILD_GUI="$gui")
  fi
  cmake "${args[@]}" >/dev/null
  local targets=()
  local t
  for t in "$@"; do targets+=(--target "$t"); done
  cmake --build "$build_dir" -j "$jobs" "${targets[@]}"
}

install_missing_packages
# scripts/fuzz and scripts/sanitize configure build folders of their own.
if [ -n "${BORESIGHT_SETUP_ONLY_PACKAGES:-}" ]; then exit 0; fi
configure_and_build "$@"
