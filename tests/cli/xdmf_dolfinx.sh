#!/usr/bin/env bash
# XDMF for FEniCSx: `ivmesh mesh --out m.xdmf` of a sphere cut by the volume's box (boundary tags 1
# on the sphere, 4 on the flat caps) at two resolutions is read by dolfinx's XDMFFile (read_mesh,
# read_meshtags "region" and "tag"); tests/cli/xdmf_poisson.py checks the tags against the geometry
# and solves a Poisson problem with Dirichlet data on tag 1 only, whose L2 error must fall at
# second order under refinement. Skipped (exit 77) when python3-dolfinx is not installed.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup xdmf_dolfinx
"$PY" -c "import dolfinx" 2> /dev/null || { echo "skip: python3-dolfinx is not installed (tools/install_deps.sh installs it)"; exit 77; }

# F = R - |x - c| on [0, 2]^3 (raw float32, c its centre), R = 1.15: the sphere leaves the box
# through its faces.
for n in 13 25; do
  "$PY" - "$tmp/s$n.raw" "$n" <<'PYCODE'
import sys
import numpy as np
n = int(sys.argv[2])
t = np.linspace(-1.0, 1.0, n)
z, y, x = np.meshgrid(t, t, t, indexing="ij")
(1.15 - np.sqrt(x * x + y * y + z * z)).astype("<f4").tofile(sys.argv[1])
PYCODE
  sp=$("$PY" -c "print(2 / ($n - 1))")
  "$IVMESH" mesh "$tmp/s$n.raw" --raw --dims $n,$n,$n --type float32 --spacing "$sp,$sp,$sp" \
    --iso 0 --tol 0 --out "$tmp/s$n.xdmf" --quiet || fail "mesh s$n.xdmf exited $?"
  [ -s "$tmp/s$n.h5" ] || fail "no s$n.h5 beside s$n.xdmf"
done
[ "$failures" = 0 ] || cli_finish
# (stderr kept aside: dolfinx's first run compiles its forms and logs every compiler line there)
"$PY" "$(dirname "${BASH_SOURCE[0]}")/xdmf_poisson.py" "$tmp/s13.xdmf" "$tmp/s25.xdmf" 2> "$tmp/py.err" ||
  { tail -20 "$tmp/py.err"; fail "dolfinx checks"; }
cli_finish
