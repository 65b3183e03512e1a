#!/usr/bin/env bash
# Installs the Debian packages ivmesh needs to build and test, when they are missing.
# Sourced or run by tools/demo.sh and tools/test.sh; extra package names may be passed as arguments.
set -euo pipefail
pkgs=(g++ clang libclang-rt-14-dev cmake ninja-build pkg-config zlib1g-dev libvulkan-dev mesa-vulkan-drivers glslang-tools
      libglm-dev catch2 nlohmann-json3-dev vulkan-tools python3 python3-numpy python3-meshio libhdf5-dev
      pybind11-dev python3-dev  # the Python module (python/)
      libpng-dev  # ivmesh slice and mesh --preview write PNG pictures
      librsvg2-bin "$@")  # rsvg-convert: to look at the --plots SVGs as PNG
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
if [ "$(id -u)" -ne 0 ]; then
  echo "ivmesh: missing Debian packages: ${missing[*]}" >&2
  echo "ivmesh: run as root, or install them with: sudo apt-get install ${missing[*]}" >&2
  exit 2
fi
echo "installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
