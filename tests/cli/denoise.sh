#!/usr/bin/env bash
# ivmesh denoise end to end: the default (parameters on stderr), explicit filters and both, a NRRD
# that reads back with the same grid; refusals (non-positive or NaN sigmas, iterations, K, malformed
# lists, a non-NRRD OUT, a missing input) with one line, exit 2 and no output file; mesh --denoise
# with timings_ms.denoise and parameters.denoise in its report; --bilateral without --denoise refused.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup denoise
write_torus "$tmp/torus.raw"
T=("$tmp/torus.raw" "${TORUS_ARGS[@]}")

"$IVMESH" denoise "${T[@]}" "$tmp/d.nrrd" 2> "$tmp/e" || fail "denoise (default) exited $?"
grep -q "default from the data" "$tmp/e" || fail "the default does not say its parameters: $(cat "$tmp/e")"
grep -q "bilateral 1,.* then diffusion 10," "$tmp/e" || fail "the default is not bilateral then diffusion: $(cat "$tmp/e")"
"$IVMESH" info "$tmp/d.nrrd" > "$tmp/info" || fail "the output does not read back"
grep -q "33 x 33 x 33" "$tmp/info" || fail "the output grid: $(cat "$tmp/info")"
"$IVMESH" denoise "${T[@]}" "$tmp/b.nrrd" --bilateral 1,0.5 --backend cpu 2> /dev/null || fail "--bilateral exited $?"
"$IVMESH" denoise "${T[@]}" "$tmp/f.nrrd" --diffusion 3,0.5 --bilateral 1,0.5 --quiet 2> "$tmp/e" || fail "both exited $?"
[ -s "$tmp/e" ] && fail "--quiet printed: $(cat "$tmp/e")"
cmp -s "$tmp/b.nrrd" "$tmp/f.nrrd" && fail "diffusion after the bilateral changed nothing"

for bad in "--bilateral 0,1" "--bilateral 1,-2" "--bilateral nan,1" "--bilateral 1" "--bilateral 1,2,3" \
           "--bilateral 1,x" "--diffusion 0,1" "--diffusion 2.5,1" "--diffusion 3,0" "--diffusion 3,nan" \
           "--diffusion 3," "--backend gpu"; do
  # shellcheck disable=SC2086
  "$IVMESH" denoise "${T[@]}" "$tmp/bad.nrrd" $bad > /dev/null 2> "$tmp/e"; rc=$?
  [ "$rc" = 2 ] || fail "denoise $bad: exit $rc, expected 2"
  [ "$(wc -l < "$tmp/e")" = 1 ] || fail "denoise $bad: not one line: $(cat "$tmp/e")"
  [ -e "$tmp/bad.nrrd" ] && fail "denoise $bad left an output file" && rm -f "$tmp/bad.nrrd"
done
"$IVMESH" denoise "${T[@]}" "$tmp/bad.vtu" > /dev/null 2>&1; rc=$?
[ "$rc" = 2 ] || fail "denoise to .vtu: exit $rc, expected 2"
"$IVMESH" denoise "$tmp/missing.nrrd" "$tmp/bad.nrrd" > /dev/null 2>&1; rc=$?
[ "$rc" = 2 ] || fail "denoise of a missing file: exit $rc, expected 2"
[ -n "$(find "$tmp" -name 'bad*' -o -name '.bad*')" ] && fail "a refused run left a file: $(ls -a "$tmp")"

# --- mesh --denoise ---
"$IVMESH" mesh "${T[@]}" --iso 0 --element tri --out "$tmp/m.off" --report "$tmp/m.json" --denoise \
  --bilateral 1,0.5 > /dev/null 2> "$tmp/e" || fail "mesh --denoise exited $?"
grep -q "denoise: bilateral 1,0.5" "$tmp/e" || fail "mesh --denoise does not say its parameters"
"$PY" - "$tmp/m.json" <<'PYCODE' || fail "mesh --denoise report"
import json, sys
j = json.load(open(sys.argv[1]))
assert "denoise" in j["timings_ms"], j["timings_ms"]
d = j["parameters"]["denoise"]
assert d["bilateral"] == {"sigma_s_voxels": 1, "sigma_r": 0.5}, d
assert "diffusion" not in d and "estimated" not in d, d
PYCODE
"$IVMESH" mesh "${T[@]}" --iso 0 --element tri --out "$tmp/n.off" --bilateral 1,1 > /dev/null 2> "$tmp/e"; rc=$?
[ "$rc" = 2 ] || fail "mesh --bilateral without --denoise: exit $rc, expected 2"
"$IVMESH" mesh "${T[@]}" --iso 0 --element tri --out "$tmp/n.off" --denoise --diffusion 0,1 > /dev/null 2> "$tmp/e"; rc=$?
[ "$rc" = 2 ] || fail "mesh --denoise --diffusion 0,1: exit $rc, expected 2"
[ -e "$tmp/n.off" ] && fail "a refused mesh --denoise left its output"
cli_finish
