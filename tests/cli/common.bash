# Shared set-up of the CLI tests, sourced after `set`: the ivmesh binary, Debian's python (meshio
# lives there), a scratch folder removed on exit, and a failure counter. Not a test itself (ctest
# runs tests/cli/*.sh).
#   cli_setup NAME [meshfacts]   skip (exit 77) without python, or without meshio and
#                                shared/tools/meshfacts.py when asked; makes $tmp
#   fail MESSAGE                 counts a failure (cli_finish reports them)
#   messages FILE                FILE's lines but the progress lines ("[ivmesh] STAGE 100% N ms",
#                                one per finished stage on a stderr that is not a terminal)
#   write_torus FILE             a torus (R 9.3, r 3.7 about z through the centre of a 33^3 grid),
#                                raw float32, F = r - distance; read it with "${TORUS_ARGS[@]}"
: "${IVMESH:?IVMESH must name the ivmesh binary}"
PY=/usr/bin/python3
facts="${SHARED:-}/tools/meshfacts.py"
failures=0
TORUS_ARGS=(--raw --dims 33,33,33 --type float32)

cli_setup() {
  [ -x "$PY" ] || { echo "skip: $PY not found"; exit 77; }
  if [ "${2:-}" = meshfacts ] && { [ ! -f "$facts" ] || ! "$PY" -c 'import meshio, numpy' 2> /dev/null; }; then
    echo "skip: meshio or meshfacts.py missing"
    exit 77
  fi
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/ivmesh_$1.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
}
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
messages() { grep -v '^\[ivmesh\] ' "$1" || true; }
cli_finish() {
  [ "$failures" = 0 ] || { echo "$failures failure(s)"; exit 1; }
  echo "ok"
}

write_torus() {
  "$PY" - "$1" <<'PYCODE'
import math, struct, sys
n, c, R, r = 33, 16.0, 9.3, 3.7
vals = []
for k in range(n):
    for j in range(n):
        for i in range(n):
            vals.append(r - math.hypot(math.hypot(i - c, j - c) - R, k - c))
open(sys.argv[1], "wb").write(struct.pack("<%df" % len(vals), *vals))
PYCODE
}
