#!/usr/bin/env bash
# tools/soak.sh [--count N] [--seed S] [--timeout T (default 120 s per command)] [--keep] [--element E]
# Meshes N random volumes (case i uses seed S+i; default N=100, S from the clock, printed) and checks
# every result. Each case: build-soak/ivmesh_soak_volume writes a random smoothed-noise NRRD
# (tools/soak/make_volume.cpp: 9..65 per axis, anisotropic spacing, mirrored frames, isovalues in
# and outside the data range, interior/interval/surface/exterior, tet/hex/tri/quad), then
#   timeout T ivmesh mesh VOL --mode M --iso A [--iso2 B] [--below] --element E --out X.vtu --report R.json
#   timeout T ivmesh check X.vtu --json
# Outcomes: a valid mesh (mesh exit 0, check exit 0), or a clear refusal (mesh exit 2 and exactly one
# stderr line "ivmesh: ..."). Failures: a crash (exit 3 or >= 128), a hang (timeout), a refusal
# without its one line, a tet or hex mesh that either checker finds invalid, the two checkers
# disagreeing, or `check` unable to read the mesh ivmesh wrote (hex meshes are repaired to a
# well-composed in-set and untangled, src/extract/well_composed.hpp and hex_untangle.hpp, so an
# invalid hex mesh is a failure like an invalid tet mesh). Surface meshes (tri/quad) may be open at
# the volume's edge: check's exit 0 or 1 is accepted for them. --element E runs only the cases whose
# generated element is E (the others are skipped and counted; seeds keep their cases).
# A failing case prints its seed and a one-line command reproducing it; its files are kept in
# build-soak/failures/SEED/ (or IVMESH_SOAK_BUILD's). Exit 0 when no case failed.
set -uo pipefail
cd "$(dirname "$0")/.."
count=100 seed=$(( $(date +%s) % 1000000007 )) tlimit=120 keep=0 known_ok=0 only_element=
while [ $# -gt 0 ]; do
  case "$1" in
    --count) count=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --timeout) tlimit=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --element) only_element=$2; shift 2 ;;
    # Mesher defects still open on the mesher issue (an invalid tet mesh, topology subdivision that
    # does not converge, a case past the time limit) are listed with their seeds but do not fail
    # the run; crashes, broken refusals and unreadable output still do.
    --known-defects-ok) known_ok=1; shift ;;
    *) echo "usage: tools/soak.sh [--count N] [--seed S] [--timeout T] [--keep] [--known-defects-ok] [--element E]" >&2; exit 2 ;;
  esac
done
B=${IVMESH_SOAK_BUILD:-build-soak}  # tools/test.sh points this at build/ (already built there)
if [ ! -f "$B/build.ninja" ]; then
  cmake -S . -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=Release -DIVMESH_TESTS=OFF >/dev/null || exit 2
fi
cmake --build "$B" -j "${IVMESH_JOBS:-2}" --target ivmesh ivmesh_soak_volume >/dev/null || { echo "soak: build failed" >&2; exit 2; }
IV=$B/ivmesh GEN=$B/ivmesh_soak_volume
work=$(mktemp -d "${TMPDIR:-/tmp}/ivmesh_soak.XXXXXX")
trap 'rm -rf "$work"' EXIT
echo "soak: $count cases, seeds $seed..$((seed + count - 1)), ${tlimit}s limit per command"

# One line from check --json: its problems, the bad counts, and the first examples.
problems() {
  python3 - "$1" <<'PY' 2>/dev/null | cut -c1-400
import json, sys
d = json.load(open(sys.argv[1]))
keys = ["inverted", "zero_volume", "nonconforming_faces", "hanging_nodes", "duplicate_elements", "unused_vertices"]
b = d.get("boundary", {})
bk = ["open_edges", "nonmanifold_edges", "nonmanifold_vertices", "misoriented_edges", "folds", "stored_faces_unmatched"]
bad = [f"{k}={d[k]}" for k in keys if d.get(k)] + [f"{k}={b[k]}" for k in bk if b.get(k)]
print(d.get("problems"), " ".join(bad), "examples:", json.dumps(d.get("examples", {}))[:200])
PY
}
n_valid=0 n_refused=0 n_skipped=0 n_surf_open=0 n_fail=0 n_unexpected_ok=0 n_known=0
known=()
declare -A by_kind
fails=()
start=$SECONDS
for ((i = 0; i < count; i++)); do
  s=$((seed + i))
  vol=$work/v.nrrd out=$work/m.vtu rep=$work/r.json
  rm -f "$vol" "$out" "$rep"
  params=$("$GEN" "$s" "$vol") || { echo "soak: generator failed for seed $s" >&2; n_fail=$((n_fail + 1)); continue; }
  DIMS= SPACING= SMOOTH= MODE= ISO= ISO2= BELOW= ELEMENT= OUTER= EXPECT=
  eval "$params"
  if [ -n "$only_element" ] && [ "$ELEMENT" != "$only_element" ]; then n_skipped=$((n_skipped + 1)); continue; fi
  args=(--mode "$MODE" --iso "$ISO" --element "$ELEMENT")
  [ -n "$ISO2" ] && args+=(--iso2 "$ISO2")
  [ "$BELOW" = 1 ] && args+=(--below)
  [ "$MODE" = exterior ] && args+=(--outer "$OUTER")
  cmd="$IV mesh VOL.nrrd ${args[*]} --out X.vtu --report R.json"
  repro="$GEN $s VOL.nrrd && $cmd && $IV check X.vtu --json"
  timeout "$tlimit" "$IV" mesh "$vol" "${args[@]}" --out "$out" --report "$rep" --quiet >"$work/mesh.out" 2>"$work/mesh.err"
  mrc=$?
  why=
  crc=-
  case $mrc in
    0|1)
      if [ ! -s "$out" ]; then why="mesh exit $mrc but no output file"
      else
        timeout "$tlimit" "$IV" check "$out" --json >"$work/check.json" 2>"$work/check.err"
        crc=$?
        if [ $crc -ge 2 ]; then why="check exit $crc on the mesh ivmesh wrote"
        elif [ "$ELEMENT" = tri ] || [ "$ELEMENT" = quad ]; then
          [ $crc -eq 1 ] && n_surf_open=$((n_surf_open + 1)) || n_valid=$((n_valid + 1))
        elif [ $crc -ne $mrc ]; then why="checkers disagree: mesh exit $mrc (built-in check), ivmesh check exit $crc"
        elif [ $crc -eq 1 ]; then why="invalid $ELEMENT mesh"
        else n_valid=$((n_valid + 1)); [ "$EXPECT" = refuse ] && n_unexpected_ok=$((n_unexpected_ok + 1))
        fi
      fi ;;
    2)
      lines=$(wc -l <"$work/mesh.err")
      if [ "$lines" -eq 1 ] && grep -q '^ivmesh: ' "$work/mesh.err"; then
        n_refused=$((n_refused + 1))
        k=$(sed -e 's/^ivmesh: //' -e 's/-\{0,1\}[0-9][0-9.e+-]*/N/g' "$work/mesh.err" | cut -c1-70)
        by_kind[$k]=$(( ${by_kind[$k]:-0} + 1 ))
      else why="exit 2 without exactly one 'ivmesh: ...' line"; fi ;;
    124|137) why="hang: no result within ${tlimit}s" ;;
    3)
      if [ "$(wc -l <"$work/mesh.err")" -eq 1 ] && grep -q 'did not converge' "$work/mesh.err"; then
        why="topology subdivision did not converge"
      else why="crash: mesh exit 3"; fi ;;
    *) why="crash: mesh exit $mrc" ;;
  esac
  # (An invalid hex mesh, or checkers disagreeing on one, is never waived.)
  if [ $known_ok = 1 ] && [ -n "$why" ] && ! { [ "$ELEMENT" = hex ] && [[ "$why" = checkers\ disagree* ]]; }; then
    case "$why" in
      "invalid tet mesh"|checkers\ disagree*|hang:*|"topology subdivision did not converge")
        n_known=$((n_known + 1)); known+=("$s")
        echo "soak: known mesher defect (not failed): seed $s: $why"
        echo "      params: $params"
        [ -s "$work/check.json" ] && echo "      check: $(problems "$work/check.json")"
        why= ;;
    esac
  fi
  if [ -n "$why" ]; then
    n_fail=$((n_fail + 1)); fails+=("$s")
    echo "soak: FAIL seed $s: $why"
    echo "      params: $params"
    echo "      reproduce: tools/soak.sh --count 1 --seed $s   (or: $repro)"
    sed 's/^/      mesh stderr: /' "$work/mesh.err" | head -5
    [ -s "$work/check.json" ] && echo "      check: $(problems "$work/check.json")"
    keepdir=$B/failures/$s
    mkdir -p "$keepdir" && cp "$work"/* "$keepdir"/ 2>/dev/null
  fi
  rm -f "$work/check.json" "$work/check.err"
  [ $(( (i + 1) % 100 )) -eq 0 ] && echo "soak: $((i + 1))/$count done ($((SECONDS - start))s): valid $n_valid, refused $n_refused, open surfaces $n_surf_open, FAILED $n_fail"
done
echo "soak: $count cases in $((SECONDS - start))s: valid $n_valid, refused $n_refused (clear one-line refusals), surfaces open at the edge $n_surf_open, known mesher defects $n_known, FAILED $n_fail"
[ $n_skipped -gt 0 ] && echo "soak: $n_skipped cases skipped (element not $only_element)"
[ $n_known -gt 0 ] && echo "soak: known mesher defect seeds (reproduce with --count 1 --seed S): ${known[*]}"
[ $n_unexpected_ok -gt 0 ] && echo "soak: $n_unexpected_ok cases the generator expected to be refused were meshed validly"
for k in "${!by_kind[@]}"; do echo "soak: refusal x${by_kind[$k]}: $k"; done | sort
[ $n_fail -gt 0 ] && echo "soak: failing seeds: ${fails[*]}"
[ $n_fail -eq 0 ]
