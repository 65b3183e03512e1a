#!/usr/bin/env bash
# Hex meshes written by `ivmesh mesh --element hex` (.vtu and .msh), cross-checked between
# `ivmesh check --json` and the independent meshio tool shared/tools/meshfacts.py: valid, no
# inverted tet in meshfacts' 5-tet split of each hex, equal point/hex counts, closed boundary with
# the same components (Euler, genus) as the truth, volumes agreeing (the checker's trilinear hex
# volume vs meshfacts' tet split) and near the analytic one; the report's well-composed counter.
# Cases: a torus (genus 1), the phantom (genus {0, 1}), nested spheres as an interval (tags 1, 2).
# Exit 77 (skip) when meshio or meshfacts.py is missing.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup hexfacts meshfacts

"$IVMESH" phantom --size 33 --out "$tmp/ph.nrrd" > /dev/null || { echo "FAIL: ivmesh phantom"; exit 1; }
write_torus "$tmp/torus.raw"
"$PY" - "$tmp" <<'PYCODE'
import math, struct, sys
n, c = 33, 16.0
shell = []
for k in range(n):
    for j in range(n):
        for i in range(n):
            shell.append(math.sqrt((i - c) ** 2 + (j - c) ** 2 + (k - c) ** 2))
open(sys.argv[1] + "/shell.raw", "wb").write(struct.pack("<%df" % len(shell), *shell))
PYCODE

# name, truth volume, truth genus list, truth tags, input arguments...
cross_check() {
  local name=$1 vol=$2 genus=$3 tags=$4
  shift 4
  for ext in vtu msh; do
    local out="$tmp/$name.$ext"
    rc=0; "$IVMESH" mesh "$@" --element hex --out "$out" --report "$tmp/$name.$ext.report" --quiet 2> "$tmp/err" || rc=$?
    [ "$rc" = 0 ] || { fail "$name.$ext: ivmesh mesh exit $rc ($(cat "$tmp/err"))"; continue; }
    rc=0; "$IVMESH" check "$out" --json > "$tmp/$name.$ext.json" || rc=$?
    [ "$rc" = 0 ] || fail "$name.$ext: ivmesh check exit $rc (expected 0: valid)"
    "$PY" "$facts" "$out" > "$tmp/$name.$ext.facts" || { fail "$name.$ext: meshfacts.py failed"; continue; }
    "$PY" - "$tmp/$name.$ext.json" "$tmp/$name.$ext.facts" "$tmp/$name.$ext.report" "$vol" "$genus" "$tags" <<'PYCODE' || fail "$name.$ext: ivmesh check vs meshfacts.py"
import ast, json, sys
j = json.load(open(sys.argv[1])); f = json.load(open(sys.argv[2])); rep = json.load(open(sys.argv[3]))
vol, genus, tags = float(sys.argv[4]), ast.literal_eval(sys.argv[5]), ast.literal_eval(sys.argv[6])
print("%-10s check: valid %s volume %.3f sj_min %.3g comps %s | meshfacts: volume %.3f inverted %d comps %s | flips %d" % (
    sys.argv[1].split("/")[-1], j["valid"], j["volume"], j["quality"]["scaled_jacobian"]["min"],
    [(c["euler"], c["genus"], c["tag"]) for c in j["boundary"]["components"]], f["volume"], f["inverted"],
    [(c["euler"], c["genus"]) for c in f["boundary_components"]], rep["counters"]["well_composed_flips"]))
assert j["valid"] is True, j.get("problems")
assert j["inverted"] == 0 and j["zero_volume"] == 0 and f["inverted"] == 0, (j["inverted"], f["inverted"])
assert j["quality"]["scaled_jacobian"]["min"] > 0
assert j["counts"]["hexes"] == f["hexes"] and j["counts"]["vertices"] == f["points"], (j["counts"], f)
assert j["counts"]["tets"] == 0 and f["tets"] == 0
assert f["faces_shared_3plus"] == 0
assert j["boundary"]["closed"] is True and j["boundary"]["manifold"] is True and f["boundary_closed"] is True
jc, fc = j["boundary"]["components"], f["boundary_components"]
assert len(jc) == len(fc), (jc, fc)
assert sorted((c["euler"], c["genus"]) for c in jc) == sorted((c["euler"], c["genus"]) for c in fc), (jc, fc)
assert sorted(c["genus"] for c in fc) == genus, ([c["genus"] for c in fc], genus)
assert sorted(c["tag"] for c in jc) == tags, ([c["tag"] for c in jc], tags)
assert abs(j["volume"] - f["volume"]) <= 0.005 * abs(f["volume"]), (j["volume"], f["volume"])
assert abs(f["volume"] - vol) <= 0.03 * vol, (f["volume"], vol)
assert "well_composed_flips" in rep["counters"] and rep["counters"]["inverted_after_untangle"] == 0
PYCODE
  done
}

# Torus: 2 pi^2 R r^2. Phantom at 33: h = 14, V = h^3 * 1.0283983. Shell: 4/3 pi (r2^3 - r1^3).
cross_check torus 2513.14 "[1]" "[1]" "$tmp/torus.raw" "${TORUS_ARGS[@]}" --iso 0
cross_check phantom 2821.92 "[0, 1]" "[1, 1]" "$tmp/ph.nrrd" --iso 0
cross_check shell 6982.6 "[0, 0]" "[1, 2]" "$tmp/shell.raw" --raw --dims 33,33,33 --type float32 --mode interval --iso 5.3 --iso2 12.2

cli_finish
