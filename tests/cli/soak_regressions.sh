#!/usr/bin/env bash
# Soak cases that once produced invalid tet meshes, replayed from their seeds (tools/soak.sh prints
# the seed of a failing case; the generator rebuilds the same volume and parameters from it). Each
# must now mesh and pass the checker.
#   1319, 1505  exterior/sphere: a leaf with out corners but in points on a split face was taken
#               for empty, leaving a hole (DualContext::kind now looks at the whole leaf boundary)
#   1000        interval: a boundary fold at the volume's cap
#   1195, 1876  tets inverted after untangling: in points on the cap plane, minimisers of four cells
#               collapsed onto their shared edge (cap points now count as beyond it; joint untangle)
#   32417       interval over rough noise: 2 tets inverted after untangling at a 2:1 transition,
#               where fixed interior lattice points and minimisers pinned on their cell faces made
#               every one-vertex move fail (interior lattice points may now move in a second pass)
#   40760       the same, where the neighbours had to make room (a third pass sweeps two rings
#               around what is still bad, in a box 1.5 times the cell's)
set -euo pipefail
: "${IVMESH:?IVMESH must name the ivmesh binary}"
GEN=$(dirname "$IVMESH")/ivmesh_soak_volume
[ -x "$GEN" ] || { echo "SKIP: $GEN not built"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
for s in 1319 1505 1000 1195 1876 32417 40760; do
  DIMS= SPACING= SMOOTH= MODE= ISO= ISO2= BELOW= ELEMENT= OUTER= EXPECT=
  eval "$("$GEN" "$s" "$tmp/v.nrrd")"
  args=(--mode "$MODE" --iso "$ISO" --element "$ELEMENT")
  [ -n "$ISO2" ] && args+=(--iso2 "$ISO2")
  [ "$BELOW" = 1 ] && args+=(--below)
  [ "$MODE" = exterior ] && args+=(--outer "$OUTER")
  rc=0
  "$IVMESH" mesh "$tmp/v.nrrd" "${args[@]}" --out "$tmp/m.vtu" --quiet 2>"$tmp/err" || rc=$?
  crc=0
  [ $rc -eq 0 ] && { "$IVMESH" check "$tmp/m.vtu" >"$tmp/check" || crc=$?; }
  if [ $rc -ne 0 ] || [ $crc -ne 0 ]; then
    echo "FAIL: seed $s (${args[*]}): mesh exit $rc, check exit $crc"; cat "$tmp/err"; head -3 "$tmp/check" 2>/dev/null
    fail=1
  else
    echo "ok: seed $s $(head -1 "$tmp/check")"
  fi
done
exit $fail
