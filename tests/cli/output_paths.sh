#!/usr/bin/env bash
# Early output checks: every output path (mesh --out/--report, phantom --out, convert OUT,
# improve OUT) is checked before any work: a missing folder, a path that is a folder, a folder
# that is a file (and, when not root, a read-only folder) each give one line naming the path and
# exit 2, at once (well before the mesh of a 129^3 phantom could finish), with nothing written.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup output_paths

"$IVMESH" phantom --size 129 --out "$tmp/big.nrrd" > /dev/null || { echo "FAIL: phantom exited $?"; exit 1; }
"$IVMESH" phantom --size 17 --out "$tmp/small.nrrd" > /dev/null || { echo "FAIL: phantom exited $?"; exit 1; }
"$IVMESH" mesh "$tmp/small.nrrd" --iso 0 --out "$tmp/small.mesh" --quiet || { echo "FAIL: mesh exited $?"; exit 1; }
mkdir "$tmp/adir" "$tmp/d.vtu" "$tmp/r.json"
touch "$tmp/afile"
before=$(ls -a "$tmp" | sort)

expect_refused() {  # $1 what, $2 text the message must hold, then ivmesh arguments
  local what=$1 needle=$2
  shift 2
  local t0=$SECONDS rc=0
  "$IVMESH" "$@" > "$tmp/out.txt" 2> "$tmp/err.txt" || rc=$?
  [ "$rc" = 2 ] || { fail "$what: exit $rc, expected 2 ($(cat "$tmp/err.txt"))"; return; }
  [ "$(wc -l < "$tmp/err.txt")" = 1 ] || fail "$what: stderr is not one line: $(cat "$tmp/err.txt")"
  grep -q "^ivmesh: .*$needle" "$tmp/err.txt" || fail "$what: message lacks '$needle': $(cat "$tmp/err.txt")"
  [ $((SECONDS - t0)) -le 2 ] || fail "$what: refused only after $((SECONDS - t0)) s (after the work?)"
  [ ! -s "$tmp/out.txt" ] || fail "$what: printed on stdout: $(cat "$tmp/out.txt")"
  rm -f "$tmp/out.txt" "$tmp/err.txt"
  [ "$(ls -a "$tmp" | sort)" = "$before" ] || fail "$what: files changed: $(ls -a "$tmp")"
}
BIG=(mesh "$tmp/big.nrrd" --iso 0 --tol 0)
expect_refused "mesh --out in a missing folder" "does not exist" "${BIG[@]}" --out "$tmp/nodir/m.vtu"
expect_refused "mesh --out is a folder" "is a folder" "${BIG[@]}" --out "$tmp/d.vtu"
expect_refused "mesh --out under a file" "not a folder" "${BIG[@]}" --out "$tmp/afile/m.vtu"
expect_refused "mesh --report in a missing folder" "--report .*does not exist" "${BIG[@]}" --out "$tmp/m.vtu" --report "$tmp/nodir/r.json"
expect_refused "mesh --report is a folder" "--report .*is a folder" "${BIG[@]}" --out "$tmp/m.vtu" --report "$tmp/r.json"
expect_refused "mesh --tol list, one bad report" "does not exist" mesh "$tmp/big.nrrd" --iso 0 --tol 0.5,2 \
  --out "$tmp/m_{tol}.vtu" --report "$tmp/r{tol}/r.json"
# The output is checked before the input is even opened: a missing input is not what it reports.
expect_refused "mesh: output checked before input" "--out .*does not exist" mesh "$tmp/none.nrrd" --iso 0 --out "$tmp/nodir/m.vtu"
expect_refused "phantom --out in a missing folder" "does not exist" phantom --size 400 --out "$tmp/nodir/p.nrrd"
expect_refused "convert OUT in a missing folder" "does not exist" convert "$tmp/small.mesh" "$tmp/nodir/m.vtu"
expect_refused "improve OUT is a folder" "is a folder" improve "$tmp/small.mesh" "$tmp/d.vtu" --volume "$tmp/small.nrrd" --iso 0
if [ "$(id -u)" != 0 ]; then
  chmod a-w "$tmp/adir"
  expect_refused "mesh --out in a read-only folder" "not writable" "${BIG[@]}" --out "$tmp/adir/m.vtu"
  chmod u+w "$tmp/adir"
else
  echo "skip: the read-only folder case (root may write anywhere)"
fi
cli_finish
