#!/usr/bin/env bash
# ivmesh info: text and --json output on a raw volume made here (and on shared data when present),
# and one-line errors with exit code 2 for a missing file, an unknown extension, an unknown option,
# a raw file without --dims and a truncated file.
set -u
: "${IVMESH:?IVMESH must name the ivmesh binary}"
PY=/usr/bin/python3
[ -x "$PY" ] || { echo "skip: $PY not found"; exit 77; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ivmesh_info.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A 4x3x2 uint8 raw volume with values 0..23 (octal escapes keep it free of any helper tool).
bytes=""
for i in $(seq 0 23); do bytes+=$(printf '\\%03o' "$i"); done
printf "$bytes" > "$tmp/v.raw"
[ "$(stat -c %s "$tmp/v.raw")" = 24 ] || fail "could not make the test raw file"

out=$("$IVMESH" info "$tmp/v.raw" --dims 4,3,2 --type uint8 --spacing 0.5,1,2 --json) || fail "info --json exited $?"
echo "$out" | "$PY" -c '
import json, sys
j = json.load(sys.stdin)
for k in ("dims", "spacing", "origin", "direction", "type", "min", "max", "histogram", "file"):
    assert k in j, "missing key " + k
assert j["dims"] == [4, 3, 2], j["dims"]
assert j["spacing"] == [0.5, 1, 2], j["spacing"]
assert j["origin"] == [0, 0, 0]
assert j["direction"] == [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
assert j["type"] == "uint8"
assert j["min"] == 0 and j["max"] == 23, (j["min"], j["max"])
assert sum(j["histogram"]["counts"]) == 24 and len(j["histogram"]["counts"]) == 16
' || fail "info --json output is wrong: $out"

text=$("$IVMESH" info "$tmp/v.raw" --dims 4,3,2 --type uint8) || fail "info (text) exited $?"
for word in "dims:" "4 x 3 x 2" "uint8" "spacing:" "origin:" "directions:" "range:" "histogram"; do
  echo "$text" | grep -qF -- "$word" || fail "text output lacks '$word': $text"
done

if [ -n "${SHARED:-}" ] && [ -f "$SHARED/data/hydrogen_orbital.nrrd" ]; then
  "$IVMESH" info "$SHARED/data/hydrogen_orbital.nrrd" --json | "$PY" -c '
import json, sys
j = json.load(sys.stdin)
assert j["dims"] == [64, 64, 64] and j["type"] == "float32", j
assert j["min"] >= 0 and abs(j["max"] - 1) < 1e-4, (j["min"], j["max"])
' || fail "info on hydrogen_orbital.nrrd"
fi

# Errors: exit code 2 and exactly one line "ivmesh: ..." on stderr naming the fault.
expect_error() {  # expect_error WHAT PATTERN ARGS...
  local what=$1 pattern=$2
  shift 2
  local err rc
  err=$("$IVMESH" info "$@" 2>&1 >/dev/null)
  rc=$?
  [ "$rc" = 2 ] || fail "$what: exit code $rc, expected 2 ($err)"
  [ "$(printf '%s\n' "$err" | wc -l)" = 1 ] || fail "$what: expected one line, got: $err"
  case "$err" in ivmesh:*) ;; *) fail "$what: message does not start with 'ivmesh:': $err" ;; esac
  printf '%s\n' "$err" | grep -qiE -- "$pattern" || fail "$what: message lacks /$pattern/: $err"
}
expect_error "missing file" "no such file" "$tmp/none.nrrd"
printf 'abc' > "$tmp/data.xyz"
expect_error "unknown extension" "unknown volume file extension" "$tmp/data.xyz"
expect_error "unknown option" "unknown option --frobnicate" "$tmp/v.raw" --frobnicate
expect_error "raw without --dims" "--dims" "$tmp/v.raw"
expect_error "raw size mismatch" "does not match" "$tmp/v.raw" --dims 4,3,3 --type uint8
printf 'NRRD0004\ntype: int16\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\n\n0123456789' > "$tmp/t.nrrd"
expect_error "truncated file" "truncated" "$tmp/t.nrrd"
expect_error "no file argument" "missing argument"
echo "ok"
