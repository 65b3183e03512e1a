#!/usr/bin/env bash
# Resource bounds: a header announcing more data than the file holds, or more than --max-memory
# allows, is refused with one line `ivmesh: ...` and exit 2, before anything big is allocated (peak
# RSS is checked when /usr/bin/time is available). NRRD (raw and gzip), MetaImage and NIfTI-1 headers
# claiming 2000^3 floats on tiny files; --max-memory 1M on a normal 65^3 volume (info and mesh);
# a limit just large enough lets it through.
set -euo pipefail
: "${IVMESH:?IVMESH must name the ivmesh binary}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
rss_cap_kb=400000  # 400 MB: far below the 32 GB claimed, above an ASan build's own overhead

# refuse WHAT PATTERN ARGS...: expects exit 2, exactly one stderr line `ivmesh: ...` matching PATTERN.
refuse() {
  local what=$1 pattern=$2; shift 2
  local rc=0
  if [ -x /usr/bin/time ]; then
    /usr/bin/time -f '%M' -o "$tmp/rss" "$IVMESH" "$@" >"$tmp/out" 2>"$tmp/err" || rc=$?
  else
    "$IVMESH" "$@" >"$tmp/out" 2>"$tmp/err" || rc=$?
  fi
  [ "$rc" -eq 2 ] || { cat "$tmp/err" >&2; fail "$what: exit $rc, expected 2"; }
  # (mesh prints a progress line, "[ivmesh] ...", per finished stage before it)
  [ "$(grep -vc '^\[ivmesh\] ' "$tmp/err")" -eq 1 ] || { cat "$tmp/err" >&2; fail "$what: expected one stderr line"; }
  [ "$(grep -v '^\[ivmesh\] ' "$tmp/err" | grep -c '^ivmesh: ')" -eq 1 ] || fail "$what: stderr does not start with 'ivmesh: '"
  grep -Eq "$pattern" "$tmp/err" || { cat "$tmp/err" >&2; fail "$what: message does not match /$pattern/"; }
  # Not under ASan (tools/test.sh --sanitize sets IVMESH_SANITIZED): its shadow memory makes even an
  # untouched address-space reservation count in RSS.
  if [ -s "$tmp/rss" ] && [ -z "${IVMESH_SANITIZED:-}" ]; then
    local kb; kb=$(tail -1 "$tmp/rss")
    [ "$kb" -lt "$rss_cap_kb" ] || fail "$what: peak RSS ${kb} KB: allocated before refusing"
  fi
  echo "ok: $what: $(cat "$tmp/err")"
}

hdr='type: float\ndimension: 3\nsizes: 2000 2000 2000\n'
printf "NRRD0004\n${hdr}encoding: raw\n\nabcd" >"$tmp/big.nrrd"
printf "NRRD0004\n${hdr}encoding: gzip\n\n" >"$tmp/bigz.nrrd"
printf 'tiny' | gzip -c >>"$tmp/bigz.nrrd"
printf 'NDims = 3\nDimSize = 2000 2000 2000\nElementType = MET_FLOAT\nElementDataFile = LOCAL\nabcd' >"$tmp/big.mha"
python3 - "$tmp/big.nii" <<'PY'
import struct, sys
h = bytearray(352)
struct.pack_into('<i', h, 0, 348)
struct.pack_into('<8h', h, 40, 3, 2000, 2000, 2000, 1, 1, 1, 1)
struct.pack_into('<hh', h, 70, 16, 32)
struct.pack_into('<8f', h, 76, 1, 1, 1, 1, 0, 0, 0, 0)
struct.pack_into('<f', h, 108, 352.0)
h[344:348] = b'n+1\0'
open(sys.argv[1], 'wb').write(bytes(h) + b'abcd')
PY

for f in big.nrrd bigz.nrrd big.mha big.nii; do
  # Default limit (half the RAM): refused by the memory bound or by the file size.
  refuse "info $f" '2000x2000x2000|32000000000|bytes' info "$tmp/$f"
  refuse "mesh $f" '2000x2000x2000|32000000000|bytes' mesh "$tmp/$f" --iso 0 --out "$tmp/x.vtu"
  # A limit above the claim: the tiny file itself must be the reason (raw: before allocation;
  # compressed: the bounded inflater runs dry long before 32 GB).
  refuse "info $f --max-memory 64G" "$(basename "$f")" info "$tmp/$f" --max-memory 64G
  [ ! -e "$tmp/x.vtu" ] || fail "a refused mesh left an output file"
done

"$IVMESH" phantom --size 65 --out "$tmp/p65.nrrd" >/dev/null
refuse "info --max-memory 1M on 65^3" 'limit|max-memory' info "$tmp/p65.nrrd" --max-memory 1M
refuse "mesh --max-memory 1M on 65^3" 'limit|max-memory' mesh "$tmp/p65.nrrd" --iso 0 --out "$tmp/x.vtu" --max-memory 1M
[ ! -e "$tmp/x.vtu" ] || fail "a refused mesh left an output file"
"$IVMESH" info "$tmp/p65.nrrd" --max-memory 2M >/dev/null || fail "--max-memory 2M refused a 1.1 MB volume"
refuse "--max-memory garbage" 'max-memory' info "$tmp/p65.nrrd" --max-memory lots
# The topology subdivision's budget bounds time too: label values (0 and 10 in a ball) meshed as
# the interval 4.5..5.5 jump across both isovalues on every boundary edge, a shell no subdivision
# resolves (at the default budget this 33³ ball meshes, slowly, into millions of tets); the frog's
# labels as 5.5..6.5 once ran 706 s before refusing, at the default budget.
/usr/bin/python3 - "$tmp/labels.raw" <<'PYCODE'
import sys
n, c = 33, 16
open(sys.argv[1], "wb").write(bytes(10 if (i - c) ** 2 + (j - c) ** 2 + (k - c) ** 2 < 100 else 0
                                    for k in range(n) for j in range(n) for i in range(n)))
PYCODE
refuse "labels as an interval" 'sub-voxel cells.*label' mesh "$tmp/labels.raw" --raw --dims 33,33,33 --type uint8 \
  --mode interval --iso 4.5 --iso2 5.5 --max-splits 5000 --out "$tmp/x.vtu"
[ ! -e "$tmp/x.vtu" ] || fail "a refused mesh left an output file"
frog="${SHARED:-}/data/frog_tissue_labels.nrrd"
if [ -n "${SHARED:-}" ] && [ -f "$frog" ]; then
  refuse "frog labels as an interval" 'sub-voxel cells' mesh "$frog" --mode interval --iso 5.5 --iso2 6.5 --out "$tmp/x.vtu"
fi
echo "resource bounds: all ok"
