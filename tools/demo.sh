#!/usr/bin/env bash
# Installs what is missing, builds ivmesh, makes the bundled phantom and meshes it, then prints a
# one-screen summary, then meshes a ball made in numpy through the Python module (`import ivmesh`).
# Outputs: out/phantom.nrrd, out/demo.vtu, out/demo-report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target ivmesh ivmesh_python
mkdir -p out
./build/ivmesh phantom --size 65 --out out/phantom.nrrd
./build/ivmesh info out/phantom.nrrd | head -8
./build/ivmesh mesh out/phantom.nrrd --mode interior --iso 0 --element tet \
  --out out/demo.vtu --report out/demo-report.json
echo "wrote out/demo.vtu (open it in ParaView) and out/demo-report.json"
# The Python module, from the build tree (cmake --install puts it in the prefix's dist-packages).
PYTHONPATH=build/python /usr/bin/python3 - <<'PY'
import numpy as np, ivmesh
z, y, x = np.mgrid[:40, :40, :40]                      # numpy volumes are indexed [z, y, x]
vol = ivmesh.Volume(12.0 - np.sqrt((x - 20.0)**2 + (y - 20.0)**2 + (z - 20.0)**2), spacing=(0.5, 0.5, 0.5))
m = ivmesh.mesh(vol, iso=0.0)
print("python: import ivmesh %s: %r, valid %s" % (ivmesh.__version__, m, ivmesh.check(m)["valid"]))
PY
