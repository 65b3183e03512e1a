#!/usr/bin/env bash
# CLI conventions: `ivmesh --version` prints CMake's project version, which every JSON report
# carries as ivmesh_version; -o is --out; a misspelt option or subcommand gets "did you mean";
# the report's counters are integers (bar the real-valued quality minima) and appear once.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup conventions
: "${SRC:?SRC must name the source tree}"

want=$(sed -n 's/^project(ivmesh VERSION \([0-9.]*\).*/\1/p' "$SRC/CMakeLists.txt")
[ -n "$want" ] || fail "no project VERSION in CMakeLists.txt"
got=$("$IVMESH" --version) || fail "--version exited $?"
[ "$got" = "ivmesh $want" ] || fail "--version printed '$got', expected 'ivmesh $want'"

"$IVMESH" phantom --size 17 -o "$tmp/p.nrrd" > /dev/null || fail "phantom -o exited $?"
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 -o "$tmp/short.vtu" --report "$tmp/r.json" --quiet || fail "mesh -o exited $?"
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 --out "$tmp/long.vtu" --quiet || fail "mesh --out exited $?"
cmp -s "$tmp/short.vtu" "$tmp/long.vtu" || fail "-o and --out wrote different files"
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 --element hex -o "$tmp/hex.vtu" --report "$tmp/hex.json" --quiet 2> /dev/null
"$IVMESH" check "$tmp/short.vtu" --json > "$tmp/check.json" || fail "check --json exited $?"
"$IVMESH" info "$tmp/p.nrrd" --json > "$tmp/info.json" || fail "info --json exited $?"
"$PY" - "$want" "$tmp/r.json" "$tmp/hex.json" "$tmp/check.json" "$tmp/info.json" <<'PYCODE' || fail "reports"
import json, sys
want, files = sys.argv[1], sys.argv[2:]
for f in files:
    j = json.load(open(f))
    assert j.get("ivmesh_version") == want, (f, j.get("ivmesh_version"))
for f in files[:2]:
    j = json.load(open(f))
    assert "extraction" not in j, "counters are duplicated as extraction"
    c = j["counters"]
    assert c, f
    real = {k for k, v in c.items() if not isinstance(v, int)}
    assert real <= {"hex_min_scaled_jacobian", "hex_min_scaled_jacobian_raw", "improve_worst_before",
                    "improve_worst_after", "pillow_undone_worst"}, (f, real)
    assert all(isinstance(v, (int, float)) for v in c.values()), c
PYCODE

expect_hint() {  # $1 text stderr must hold, then ivmesh arguments
  local needle=$1 rc=0
  shift
  "$IVMESH" "$@" > /dev/null 2> "$tmp/err" || rc=$?
  [ "$rc" = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && grep -qF -- "$needle" "$tmp/err" ||
    fail "ivmesh $*: exit $rc, expected 2 and one line with '$needle': $(cat "$tmp/err")"
}
expect_hint "unknown option --isp (did you mean --iso?)" mesh "$tmp/p.nrrd" --isp 0 -o "$tmp/x.vtu"
expect_hint "(did you mean --no-improve?)" mesh "$tmp/p.nrrd" --iso 0 --no-imporve -o "$tmp/x.vtu"
expect_hint "(did you mean --report?)" mesh "$tmp/p.nrrd" --iso 0 --reprt r.json -o "$tmp/x.vtu"
expect_hint "(did you mean 'mesh'?)" mesj "$tmp/p.nrrd"
expect_hint "unknown option -q" mesh "$tmp/p.nrrd" --iso 0 -q
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 --frobnicate 2>&1 | grep -q "did you mean" && fail "a far-off option got a suggestion"
[ ! -e "$tmp/x.vtu" ] || fail "a refused run wrote x.vtu"
"$IVMESH" mesh --help | grep -q -- "-o, --out VALUE" || fail "mesh --help does not show -o"
cli_finish
