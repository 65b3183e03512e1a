#!/usr/bin/env bash
# Meshes of the phantom and of a torus, written as .vtu and .msh by `ivmesh mesh`, cross-checked
# between `ivmesh check --json` and the independent meshio tool shared/tools/meshfacts.py: volume,
# inverted count, boundary components (count, Euler, genus) and closedness, and the analytic truth.
# Exit 77 (skip) when meshio or meshfacts.py is missing.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup meshfacts meshfacts

"$IVMESH" phantom --size 33 --out "$tmp/ph.nrrd" > /dev/null || { echo "FAIL: ivmesh phantom"; exit 1; }
write_torus "$tmp/torus.raw"

# name, truth volume, its relative tolerance, truth genus list, input arguments...
cross_check() {
  local name=$1 vol=$2 voltol=$3 genus=$4
  shift 4
  for ext in vtu msh; do
    local out="$tmp/$name.$ext"
    rc=0; "$IVMESH" mesh "$@" --out "$out" --quiet 2> "$tmp/err" || rc=$?
    [ "$rc" = 0 ] || { fail "$name.$ext: ivmesh mesh exit $rc ($(cat "$tmp/err"))"; continue; }
    rc=0; "$IVMESH" check "$out" --json > "$tmp/$name.$ext.json" || rc=$?
    [ "$rc" = 0 ] || fail "$name.$ext: ivmesh check exit $rc (expected 0: valid)"
    "$PY" "$facts" "$out" > "$tmp/$name.$ext.facts" || { fail "$name.$ext: meshfacts.py failed"; continue; }
    "$PY" - "$tmp/$name.$ext.json" "$tmp/$name.$ext.facts" "$vol" "$genus" "$voltol" <<'PYCODE' || fail "$name.$ext: ivmesh check vs meshfacts.py"
import ast, json, sys
j = json.load(open(sys.argv[1])); f = json.load(open(sys.argv[2]))
vol, genus = float(sys.argv[3]), ast.literal_eval(sys.argv[4])
print("%-10s check: valid %s volume %.3f inverted %d comps %s | meshfacts: volume %.3f inverted %d comps %s" % (
    sys.argv[1].split("/")[-1], j["valid"], j["volume"], j["inverted"],
    [(c["euler"], c["genus"]) for c in j["boundary"]["components"]], f["volume"], f["inverted"],
    [(c["euler"], c["genus"]) for c in f["boundary_components"]]))
assert j["valid"] is True, j.get("problems")
assert abs(j["volume"] - f["volume"]) <= 1e-6 * abs(f["volume"]), (j["volume"], f["volume"])
assert j["inverted"] + j["zero_volume"] == f["inverted"], (j["inverted"], j["zero_volume"], f["inverted"])
assert j["counts"]["tets"] == f["tets"] and j["counts"]["vertices"] == f["points"], (j["counts"], f)
assert j["nonconforming_detail"]["shared_3plus"] == f["faces_shared_3plus"]
assert j["boundary"]["closed"] is True and f["boundary_closed"] is True
jc, fc = j["boundary"]["components"], f["boundary_components"]
assert len(jc) == len(fc), (jc, fc)
assert sorted((c["euler"], c["genus"]) for c in jc) == sorted((c["euler"], c["genus"]) for c in fc), (jc, fc)
assert sorted(c["genus"] for c in fc) == genus, ([c["genus"] for c in fc], genus)
assert abs(f["volume"] - vol) <= float(sys.argv[5]) * vol, (f["volume"], vol)
PYCODE
  done
}

# Phantom at 33: h = 14, V = h^3 * 1.0283983 (src/synth/phantom.hpp).
cross_check phantom 2821.92 0.02 "[0, 1]" "$tmp/ph.nrrd" --iso 0
# Torus: 2 pi^2 R r^2. Its tube is 3.7 voxels thick: at the default tolerance (0.25 voxel) the
# adaptive mesh's chords lose 1.5% of it (3.4% before the improvement kept near-surface offsets);
# the uniform mesh is within 2% too.
cross_check torus 2513.14 0.03 "[1]" "$tmp/torus.raw" "${TORUS_ARGS[@]}" --iso 0
cross_check torus_uniform 2513.14 0.02 "[1]" "$tmp/torus.raw" "${TORUS_ARGS[@]}" --iso 0 --tol 0

cli_finish
