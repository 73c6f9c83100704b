#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine (run as root):
#   scripts/granbend.sh run    install what is missing, build, run the small default preset (presets/bend.json)
#   scripts/granbend.sh test   install what is missing, build, run the whole test suite (ctest)
# Idempotent: packages already present are not reinstalled, builds are incremental.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

packages=(cmake ninja-build g++ pkg-config
          libeigen3-dev libsuitesparse-dev nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
          qt6-base-dev qt6-charts-dev libqt6opengl6-dev libvtk9-dev libosmesa6-dev libpng-dev
          xvfb xauth)

install_packages() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "granbend: installing ${missing[*]}" >&2
    if [ "$(id -u)" -ne 0 ]; then echo "granbend: run as root to install packages" >&2; exit 1; fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

build() {
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$(nproc)"
}

case "${1:-}" in
  run)
    install_packages
    build
    out="${GRANBEND_OUT:-granbend-out}"
    # The GUI where a display is available, the headless run otherwise.
    mode=(--headless)
    if [ -n "${DISPLAY:-}" ]; then
      mode=()
    else
      echo "granbend: no DISPLAY, running headless (for the GUI: xvfb-run -s '-screen 0 1600x1000x24' $0 run)" >&2
    fi
    exec ./build/release/app/granbend-gui "${mode[@]}" --preset presets/bend.json --out "$out"
    ;;
  test)
    install_packages
    build
    ctest --preset release
    ;;
  *)
    echo "usage: $0 run|test" >&2
    exit 1
    ;;
esac
