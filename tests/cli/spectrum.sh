#!/usr/bin/env bash
# ivmesh spectrum end to end: the JSON keys of DESIGN §5 with one value per isovalue, a volume
# curve that never rises, an SVG that parses as XML with its four curves, one-line usage errors with
# exit 2, and mesh --iso auto choosing the boundary of a two-material volume (and refusing, exit 2,
# a volume whose spectrum suggests nothing).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup spectrum

# Two materials, 0 outside and 100 inside a ball of radius 9, blurred over about two voxels (a CT
# edge): the sharpest boundary is halfway, at 50.
"$PY" - "$tmp/ball.raw" <<'PYCODE'
import math, struct, sys
n, c = 33, 16.0
vals = [100.0 / (1.0 + math.exp(-(9.0 - math.sqrt((i - c) ** 2 + (j - c) ** 2 + (k - c) ** 2)) / 0.8))
        for k in range(n) for j in range(n) for i in range(n)]
open(sys.argv[1], "wb").write(struct.pack("<%df" % len(vals), *vals))
PYCODE
BALL=("$tmp/ball.raw" --raw --dims 33,33,33 --type float32)

"$IVMESH" spectrum "${BALL[@]}" --bins 64 --json --svg "$tmp/s.svg" > "$tmp/s.json" || fail "spectrum --json exited $?"
"$PY" - "$tmp/s.json" "$tmp/s.svg" <<'PYCODE' || fail "spectrum JSON / SVG"
import json, sys, xml.etree.ElementTree as ET
j = json.load(open(sys.argv[1]))
for k in ("isovalues", "area", "volume", "gradient_integral", "suggested"):
    assert k in j, "no " + k
    if k != "suggested": assert len(j[k]) == 64, (k, len(j[k]))
v = j["volume"]
assert all(v[i + 1] <= v[i] for i in range(63)), "volume rises"
assert len(j["suggested"]) >= 1 and abs(j["suggested"][0] - 50) < 5, j["suggested"]
svg = ET.parse(sys.argv[2]).getroot()
lines = [e for e in svg.iter() if e.tag.endswith("polyline")]
assert len(lines) == 4, len(lines)
assert all(len(e.get("points").split()) == 64 for e in lines)
PYCODE

"$IVMESH" spectrum "${BALL[@]}" > "$tmp/s.txt" || fail "spectrum text exited $?"
grep -q "suggested isovalues" "$tmp/s.txt" || fail "spectrum text: no suggestions line"

for bad in "--bins 1" "--bins x" "--range 3,1" "--range 1"; do
  # shellcheck disable=SC2086
  "$IVMESH" spectrum "${BALL[@]}" $bad > /dev/null 2> "$tmp/e"; rc=$?
  [ "$rc" = 2 ] || fail "spectrum $bad: exit $rc, expected 2"
  [ "$(wc -l < "$tmp/e")" = 1 ] || fail "spectrum $bad: not one line: $(cat "$tmp/e")"
done
"$IVMESH" spectrum "${BALL[@]}" --svg "$tmp/no/such/dir/s.svg" > /dev/null 2>&1; rc=$?
[ "$rc" = 2 ] || fail "spectrum --svg into a missing folder: exit $rc, expected 2"
"$IVMESH" spectrum "$tmp/missing.nrrd" > /dev/null 2>&1; rc=$?
[ "$rc" = 2 ] || fail "spectrum of a missing file: exit $rc, expected 2"

# --- mesh --iso auto ---
"$IVMESH" mesh "${BALL[@]}" --iso auto --out "$tmp/auto.vtu" --report "$tmp/auto.json" > "$tmp/auto.txt" ||
  fail "mesh --iso auto exited $?"
grep -q "^iso auto: " "$tmp/auto.txt" || fail "mesh --iso auto does not say what it chose"
"$PY" - "$tmp/auto.json" <<'PYCODE' || fail "mesh --iso auto report"
import json, sys
j = json.load(open(sys.argv[1]))
assert abs(j["parameters"]["iso"] - 50) < 5, j["parameters"]["iso"]
assert j["check"]["valid"], "invalid mesh"
PYCODE
# A linear ramp: the mean gradient is flat, nothing to suggest.
"$PY" - "$tmp/ramp.raw" <<'PYCODE'
import struct, sys
vals = [float(i) for k in range(9) for j in range(9) for i in range(9)]
open(sys.argv[1], "wb").write(struct.pack("<%df" % len(vals), *vals))
PYCODE
"$IVMESH" mesh "$tmp/ramp.raw" --raw --dims 9,9,9 --type float32 --iso auto --out "$tmp/r.vtu" > /dev/null 2> "$tmp/e"; rc=$?
[ "$rc" = 2 ] || fail "mesh --iso auto on a ramp: exit $rc, expected 2"
grep -q "suggests no isovalue" "$tmp/e" || fail "mesh --iso auto on a ramp: $(cat "$tmp/e")"
[ ! -e "$tmp/r.vtu" ] || fail "mesh --iso auto on a ramp left an output file"
"$IVMESH" mesh "${BALL[@]}" --mode interval --iso auto --iso2 60 --out "$tmp/i.vtu" > /dev/null 2>&1; rc=$?
[ "$rc" = 2 ] || fail "mesh --iso auto in interval mode: exit $rc, expected 2"
cli_finish
