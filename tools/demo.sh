#!/usr/bin/env bash
# Installs what is missing, builds ivmesh, makes the bundled phantom and meshes it, then prints a
# one-screen summary. Outputs: out/phantom.nrrd, out/demo.vtu, out/demo-report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target ivmesh
mkdir -p out
./build/ivmesh phantom --size 65 --out out/phantom.nrrd
./build/ivmesh info out/phantom.nrrd | head -8
./build/ivmesh mesh out/phantom.nrrd --mode interior --iso 0 --element tet \
  --out out/demo.vtu --report out/demo-report.json
echo "wrote out/demo.vtu (open it in ParaView) and out/demo-report.json"
