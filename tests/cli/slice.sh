#!/usr/bin/env bash
# ivmesh slice and mesh --preview on a sphere (R 10 voxels about the centre of a 33^3 grid, spacing
# 0.5, so the mesh's physical coordinates must be mapped back to voxels): the PNG over the volume
# decodes (tests/cli/png_decode.py) to the size the layout gives, pixels well inside the sphere's
# cut carry the region's colour (blended over grey), pixels well outside are plain grey, and the
# boundary's black outline lies on the sphere's circle; without --volume the cut is drawn on white;
# the SVG parses as XML with one <polygon> per cut tet (as the summary counts them) and a quality
# legend; --preview writes three PNGs; refusals exit 2 with one line and leave no file.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup slice
"$PY" -c "import numpy" 2> /dev/null || { echo "skip: numpy missing"; exit 77; }
here=$(dirname "${BASH_SOURCE[0]}")
"$PY" - "$tmp/s.raw" <<'PYCODE'
import sys
import numpy as np
k, j, i = np.mgrid[0:33, 0:33, 0:33].astype(np.float32)
(10 - np.sqrt((i - 16) ** 2 + (j - 16) ** 2 + (k - 16) ** 2)).astype("<f4").tofile(sys.argv[1])
PYCODE
VOL=(--raw --dims 33,33,33 --type float32 --spacing 0.5,0.5,0.5)
"$IVMESH" mesh "$tmp/s.raw" "${VOL[@]}" --iso 0 --out "$tmp/s.vtu" --preview "$tmp/prev" > "$tmp/mesh.txt" 2> /dev/null ||
  { fail "mesh --preview exited $?"; cli_finish; }
grep -q "^  preview   $tmp/prev/slice_x.png, $tmp/prev/slice_y.png, $tmp/prev/slice_z.png$" "$tmp/mesh.txt" ||
  fail "mesh summary does not list the previews: $(cat "$tmp/mesh.txt")"
"$IVMESH" slice "$tmp/s.vtu" --volume "$tmp/s.raw" "${VOL[@]}" --axis z --at 16 --out "$tmp/s.png" > "$tmp/png.txt" ||
  fail "slice png exited $?"
"$IVMESH" slice "$tmp/s.vtu" --axis x --at 8 --out "$tmp/w.png" > "$tmp/w.txt" || fail "slice (no volume) exited $?"
"$IVMESH" slice "$tmp/s.vtu" --volume "$tmp/s.raw" "${VOL[@]}" --axis y --color quality --out "$tmp/q.svg" > "$tmp/svg.txt" ||
  fail "slice svg exited $?"

PYTHONPATH="$here" "$PY" - "$tmp" <<'PYCODE' || fail "picture checks"
import re, sys
import xml.etree.ElementTree as ET
import numpy as np
from png_decode import read_png
tmp = sys.argv[1]
bad = []
def expect(ok, what):
    if not ok: bad.append(what)
tab10 = {1: (255, 127, 14), 2: (44, 160, 44)}
summary = open(tmp + "/png.txt").read()
regions = [int(r) for r in re.search(r"regions \[([0-9,]*)\]", summary).group(1).split(",")]
expect(regions == [1], "regions in the cut: %s, expected [1]" % regions)
# Over the volume: 25 px per voxel (ceil(800 / 33)), 33 voxels, plus the 150 px legend.
img = read_png(tmp + "/s.png").astype(int)
expect(img.shape == (825, 975, 3), "s.png is %s, expected 825 x 975 RGB" % (img.shape,))
yy, xx = np.mgrid[0:825, 0:825]
r = np.hypot((xx + 0.5) / 25 - 16.5, (yy + 0.5) / 25 - 16.5)  # voxels from the centre (v up: symmetric)
view = img[:, :825]
inside, outside = view[r < 8.5], view[(r > 11.5) & (r < 16)]
tinted = inside[:, 0] - inside[:, 2] > 60  # orange over grey: red well above blue
expect(tinted.all(), "%d of %d pixels inside the cut lack the region's colour" % ((~tinted).sum(), len(inside)))
grey = (outside[:, 0] == outside[:, 1]) & (outside[:, 1] == outside[:, 2])
expect(grey.all(), "%d of %d pixels outside the sphere are not grey" % ((~grey).sum(), len(outside)))
black = (view == 0).all(axis=2)
expect(black.sum() > 1000, "only %d outline pixels" % black.sum())
expect((np.abs(r[black] - 10) < 0.6).all(), "outline pixels off the circle: r %.2f..%.2f" % (r[black].min(), r[black].max()))
# No volume: white around, the pure region colour (or its darker edges) inside.
w = read_png(tmp + "/w.png").astype(int)
expect(max(w.shape[:2]) - 150 >= 800 or w.shape[1] - 150 >= 799, "w.png is only %s" % (w.shape,))
expect((w[0, 0] == 255).all() and (w[-1, 0] == 255).all(), "w.png: corners not white")
c = w[w.shape[0] // 2, (w.shape[1] - 150) // 2]
expect(tuple(c) in (tab10[1], (128, 64, 7)), "w.png centre is %s, not region 1's colour" % (c,))
# SVG: XML, one polygon per cut tet, a quality legend.
root = ET.parse(tmp + "/q.svg").getroot()
polys = root.findall(".//{http://www.w3.org/2000/svg}polygon")
cut = int(re.search(r"(\d+) tets and 0 hexes cut", open(tmp + "/svg.txt").read()).group(1))
expect(cut > 100 and len(polys) == cut, "q.svg has %d polygons for %d cut tets" % (len(polys), cut))
texts = [t.text for t in root.iter("{http://www.w3.org/2000/svg}text")]
expect("min dihedral (deg)" in texts, "q.svg lacks the quality legend: %s" % texts)
fills = {p.get("fill") for p in polys}
expect(len(fills) > 5, "quality fills: only %s" % fills)
for a in "xyz":
    p = read_png("%s/prev/slice_%s.png" % (tmp, a))
    expect(p.shape == (825, 975, 3), "preview slice_%s.png is %s" % (a, p.shape))
for b in bad: print("FAIL:", b)
sys.exit(1 if bad else 0)
PYCODE

# Refusals: exit 2, one line, no file left behind.
printf 'not a mesh' > "$tmp/bad.vtu"
before=$(ls -a "$tmp" | sort)
refuse() {  # $1 what, $2 text the message must hold, then slice arguments
  local what=$1 needle=$2 rc=0
  shift 2
  "$IVMESH" slice "$@" > "$tmp/out.txt" 2> "$tmp/err.txt" || rc=$?
  [ "$rc" = 2 ] || fail "$what: exit $rc, expected 2 ($(cat "$tmp/err.txt"))"
  [ "$(wc -l < "$tmp/err.txt")" = 1 ] || fail "$what: stderr is not one line: $(cat "$tmp/err.txt")"
  grep -q "^ivmesh: .*$needle" "$tmp/err.txt" || fail "$what: message lacks '$needle': $(cat "$tmp/err.txt")"
  rm -f "$tmp/out.txt" "$tmp/err.txt"
  [ "$(ls -a "$tmp" | sort)" = "$before" ] || fail "$what: files changed: $(ls -a "$tmp")"
}
refuse "bad axis" "--axis" "$tmp/s.vtu" --axis w --out "$tmp/r.png"
refuse "plane out of range" "outside the volume's z planes 0..32" "$tmp/s.vtu" --volume "$tmp/s.raw" "${VOL[@]}" --at 40 --out "$tmp/r.png"
refuse "plane misses the mesh" "misses the mesh" "$tmp/s.vtu" --axis y --at 100 --out "$tmp/r.png"
refuse "unreadable mesh" "bad.vtu" "$tmp/bad.vtu" --out "$tmp/r.png"
refuse "missing out folder" "does not exist" "$tmp/s.vtu" --out "$tmp/nodir/r.png"
refuse "bad extension" ".png or .svg" "$tmp/s.vtu" --out "$tmp/r.jpg"
cli_finish
