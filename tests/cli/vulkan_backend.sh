#!/usr/bin/env bash
# --backend / --device on ivmesh mesh and bench, and ivmesh compare, on lavapipe (forced through
# VK_DRIVER_FILES unless the environment names a driver): mesh --backend vulkan and --backend cpu
# write byte-identical files (tet, hex, surface, interval, anisotropic spacing), compare exits 0,
# bench --json has the DESIGN §5 keys with speedup_vs_reference, and failures are one line with
# the documented exit code (2 usage/input, 3 device) or, with auto, a clean CPU fallback.
# Skips (77) when no Vulkan device exists.
set -u
: "${IVMESH:?IVMESH must name the ivmesh binary}"
PY=/usr/bin/python3
lvp=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ] && [ -f "$lvp" ]; then
  export VK_DRIVER_FILES=$lvp VK_ICD_FILENAMES=$lvp
fi
unset IVMESH_FORCE_DEVICE_FAILURE IVMESH_DEVICE
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ivmesh_vulkan_cli.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$IVMESH" phantom --size 33 --out "$tmp/ph.nrrd" > /dev/null || { echo "FAIL: ivmesh phantom exited $?"; exit 1; }
"$IVMESH" phantom --size 25 --spacing 1,1.5,0.75 --out "$tmp/aniso.nrrd" > /dev/null || { echo "FAIL: phantom"; exit 1; }
if ! "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --backend vulkan --out "$tmp/probe.vtu" --quiet --no-check 2> "$tmp/probe.err"; then
  if grep -q "vulkan" "$tmp/probe.err"; then echo "skip: no Vulkan device ($(cat "$tmp/probe.err"))"; exit 77; fi
  echo "FAIL: mesh --backend vulkan: $(cat "$tmp/probe.err")"; exit 1
fi

# --- Byte-identical meshes from both backends. ---
same() {  # name, then mesh arguments
  local name=$1; shift
  "$IVMESH" mesh "$@" --backend cpu --out "$tmp/$name.cpu.${name##*.}" --quiet --no-check || fail "$name: cpu run exited $?"
  "$IVMESH" mesh "$@" --backend vulkan --out "$tmp/$name.vk.${name##*.}" --quiet --no-check || fail "$name: vulkan run exited $?"
  cmp -s "$tmp/$name.cpu.${name##*.}" "$tmp/$name.vk.${name##*.}" || fail "$name: --backend vulkan and cpu wrote different files"
}
same tet.vtu "$tmp/ph.nrrd" --iso 0
same hex.msh "$tmp/ph.nrrd" --iso 0 --element hex
same surf.off "$tmp/ph.nrrd" --iso 0 --mode surface
same interval.mesh "$tmp/ph.nrrd" --mode interval --iso -1.5 --iso2 1.5
same aniso.vtu "$tmp/aniso.nrrd" --iso 0.3
same below.vtu "$tmp/ph.nrrd" --iso 0 --below
# (the lines above are adaptive at the default tolerance; the uniform and a coarse one too)
same uniform.vtu "$tmp/ph.nrrd" --iso 0 --tol 0
same coarse.vtu "$tmp/ph.nrrd" --iso 0 --tol 2 --error eq5
same exterior.vtu "$tmp/ph.nrrd" --iso 0 --mode exterior --tol 1
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --backend vulkan --out "$tmp/r.vtu" --report "$tmp/r.json" --quiet --no-check ||
  fail "report run"
"$PY" - "$tmp/r.json" <<'PYCODE' || fail "mesh report: backend block"
import json, sys
b = json.load(open(sys.argv[1]))["backend"]
assert b["requested"] == "vulkan" and b["used"] == "vulkan" and b["device"], b
assert "hermite" in b["device_ms"] and "qef_solve" in b["device_ms"], b
assert b["device_ms"]["select_merge"] > 0, b  # leaf selection's merge ran on the device
PYCODE

# --- compare: agreement, JSON, bad input. ---
"$IVMESH" compare "$tmp/ph.nrrd" --iso 0 > "$tmp/cmp.txt" || fail "compare exited $? ($(tail -1 "$tmp/cmp.txt"))"
grep -q "all agree" "$tmp/cmp.txt" || fail "compare: no 'all agree'"
"$IVMESH" compare "$tmp/ph.nrrd" --iso 0 --tol 0.5 > "$tmp/cmp.txt" || fail "compare --tol 0.5 exited $? ($(tail -1 "$tmp/cmp.txt"))"
grep -q "mesh *identical" "$tmp/cmp.txt" || fail "compare --tol 0.5: meshes not identical"
"$IVMESH" compare "$tmp/ph.nrrd" --mode interval --iso -1.5 --iso2 1.5 --json > "$tmp/cmp.json" || fail "compare interval exited $?"
"$PY" - "$tmp/cmp.json" <<'PYCODE' || fail "compare JSON"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["agree"] is True and j["mesh"]["identical"] is True, j["mesh"]
assert len(j["levels"]) == 6 and j["levels"][-1]["cells"]["cpu"] == 1, len(j["levels"])
for L in j["levels"]:
    assert L["cells"]["equal"] and L["code2"]["equal"] and L["minimizer"]["ok"] and L["err"]["ok"], L
PYCODE
"$IVMESH" compare "$tmp/missing.nrrd" --iso 0 > /dev/null 2> "$tmp/e"; rc=$?
[ $rc -eq 2 ] && [ "$(wc -l < "$tmp/e")" -eq 1 ] || fail "compare of a missing file: exit $rc, $(cat "$tmp/e")"
"$IVMESH" compare "$tmp/ph.nrrd" > /dev/null 2> "$tmp/e"; rc=$?
[ $rc -eq 2 ] || fail "compare without --iso: exit $rc"
"$IVMESH" compare "$tmp/ph.nrrd" --iso 0 --device 57 > /dev/null 2> "$tmp/e"; rc=$?
[ $rc -eq 3 ] && [ "$(wc -l < "$tmp/e")" -eq 1 ] || fail "compare --device 57: exit $rc, $(cat "$tmp/e")"

# --- Options and failures on mesh: usage errors, device errors, auto's fallback. ---
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --backend gpu --out "$tmp/x.vtu" 2> "$tmp/e"; rc=$?
[ $rc -eq 2 ] && grep -q -- "--backend gpu" "$tmp/e" && [ ! -e "$tmp/x.vtu" ] || fail "--backend gpu: exit $rc, $(cat "$tmp/e")"
"$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --backend vulkan --device 57 --out "$tmp/x.vtu" 2> "$tmp/e"; rc=$?
# (after the progress lines of the stages that finished: read, classify)
[ $rc -eq 3 ] && [ "$(grep -vc '^\[ivmesh\] ' "$tmp/e")" -eq 1 ] && [ ! -e "$tmp/x.vtu" ] || fail "--device 57: exit $rc, $(cat "$tmp/e")"
for mode in noloader nodevice oom lost; do
  IVMESH_FORCE_DEVICE_FAILURE=$mode "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --backend vulkan --device 0 --out "$tmp/x.vtu" --quiet 2> "$tmp/e"; rc=$?
  [ $rc -eq 3 ] && [ "$(wc -l < "$tmp/e")" -eq 1 ] || fail "forced $mode with vulkan: exit $rc, $(cat "$tmp/e")"
  IVMESH_FORCE_DEVICE_FAILURE=$mode "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --backend auto --device 0 --out "$tmp/fb.vtu" --no-check > /dev/null 2> "$tmp/e"; rc=$?
  [ $rc -eq 0 ] && grep -q "using the CPU path" "$tmp/e" && cmp -s "$tmp/fb.vtu" "$tmp/tet.vtu.cpu.vtu" ||
    fail "forced $mode with auto: exit $rc, $(cat "$tmp/e")"
done

# --- bench: the §5 keys, both backends in one run. ---
"$IVMESH" bench --phantom 25 --backend vulkan --device 0 --repeat 1 --json > "$tmp/b.json" || fail "bench exited $?"
"$PY" - "$tmp/b.json" <<'PYCODE' || fail "bench JSON"
import json, sys
j = json.load(open(sys.argv[1]))
for k in ("device", "backend", "input", "stages", "octree_ms", "total_ms", "tets", "speedup_vs_reference", "device_ms"):
    assert k in j, k
assert j["backend"] == "vulkan" and j["speedup_vs_reference"] > 0 and j["reference"]["octree_ms"] > 0, j
PYCODE
"$IVMESH" bench --phantom 25 --backend cpu --repeat 1 > "$tmp/b.txt" || fail "bench --backend cpu exited $?"
grep -q "octree build" "$tmp/b.txt" || fail "bench table: no octree line"

# --- auto without a hardware GPU loads no driver into the process (host/probe.hpp): its peak
# memory is the CPU path's, not 50 MB more (Mesa's drivers link LLVM). A GPU machine uses it. ---
for b in cpu auto; do
  "$IVMESH" mesh "$tmp/ph.nrrd" --iso 0 --backend $b --out "$tmp/m.vtu" --report "$tmp/m_$b.json" --quiet --no-check ||
    fail "mesh --backend $b exited $?"
done
"$PY" - "$tmp/m_cpu.json" "$tmp/m_auto.json" <<'PYCODE' || fail "auto's peak memory"
import json, sys
cpu, aut = (json.load(open(f)) for f in sys.argv[1:])
peak = [r["memory"]["peak_rss_bytes"] for r in (cpu, aut)]
print("peak bytes: cpu %d, auto %d (auto used %s)" % (peak[0], peak[1], aut["backend"]["used"]))
assert peak[0] > 0
assert aut["backend"]["used"] == "vulkan" or peak[1] < peak[0] + 15e6, peak
PYCODE

[ $failures -eq 0 ] && echo "vulkan_backend: all checks passed"
exit $((failures > 0))
