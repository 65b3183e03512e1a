#!/usr/bin/env bash
# Safe writes (DESIGN §1): a write that dies (SIGKILL during a large write) or fails (disk full)
# leaves no file under the output name and an earlier file there intact. The killed run may leave
# its hidden temporary (.NAME.tmp.PID.N) behind — nothing can clean up after SIGKILL — but never a
# partial file under NAME. The disk-full case needs a tiny tmpfs (root and mount); skipped otherwise.
set -euo pipefail
: "${IVMESH:?IVMESH must name the ivmesh binary}"
tmp=$(mktemp -d)
mnt=
cleanup() { [ -n "$mnt" ] && umount "$mnt" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. SIGKILL while `ivmesh phantom --size 400 --raw` (256 MB) is writing over an earlier file.
"$IVMESH" phantom --size 17 --out "$tmp/p.nrrd" >/dev/null
cp "$tmp/p.nrrd" "$tmp/before.nrrd"
"$IVMESH" phantom --size 400 --raw --out "$tmp/p.nrrd" >/dev/null 2>&1 &
pid=$!
killed=0
for _ in $(seq 1 6000); do  # up to 10 minutes (an ASan build computes the phantom slowly)
  t=$(find "$tmp" -maxdepth 1 -name '.p.nrrd.tmp.*' -size +1M 2>/dev/null | head -1)
  if [ -n "$t" ]; then kill -KILL "$pid"; killed=1; break; fi
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
wait "$pid" 2>/dev/null || true
[ "$killed" = 1 ] || fail "phantom finished (or died) before its temporary file grew past 1 MB"
cmp -s "$tmp/p.nrrd" "$tmp/before.nrrd" || fail "the earlier p.nrrd changed after the killed write"
"$IVMESH" info "$tmp/p.nrrd" >/dev/null || fail "the earlier p.nrrd is no longer readable"
echo "ok: SIGKILL during a 256 MB write left the earlier file intact (temporary: $(basename "$t"))"
# Same for a fresh name: nothing may appear under it.
"$IVMESH" phantom --size 400 --raw --out "$tmp/q.nrrd" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 6000); do
  [ -n "$(find "$tmp" -maxdepth 1 -name '.q.nrrd.tmp.*' -size +1M 2>/dev/null)" ] && { kill -KILL "$pid"; break; }
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
wait "$pid" 2>/dev/null || true
[ ! -e "$tmp/q.nrrd" ] || fail "a killed write left q.nrrd"
echo "ok: SIGKILL during a write to a new name left no file under it"

# 2. Disk full: a 1 MB tmpfs holding an earlier small file; phantom (8 MB raw) and mesh must fail
# with exit 3 and one line, leaving the earlier files intact and no temporaries.
mkdir "$tmp/mnt"
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=1m tmpfs "$tmp/mnt" 2>/dev/null; then
  mnt=$tmp/mnt
  "$IVMESH" phantom --size 9 --out "$mnt/p.nrrd" >/dev/null
  cp "$mnt/p.nrrd" "$tmp/small.nrrd"
  rc=0
  "$IVMESH" phantom --size 129 --raw --out "$mnt/p.nrrd" >/dev/null 2>"$tmp/err" || rc=$?
  [ "$rc" -eq 3 ] || { cat "$tmp/err" >&2; fail "phantom on a full disk: exit $rc, expected 3"; }
  [ "$(wc -l <"$tmp/err")" -eq 1 ] && grep -q '^ivmesh: ' "$tmp/err" || fail "phantom on a full disk: expected one 'ivmesh: ' line"
  cmp -s "$mnt/p.nrrd" "$tmp/small.nrrd" || fail "the earlier file changed after a failed write"
  echo "ok: disk full: $(cat "$tmp/err")"
  # A mesh too large for the remaining space (the uniform one), over an earlier mesh.
  "$IVMESH" phantom --size 33 --out "$tmp/p33.nrrd" >/dev/null
  printf 'earlier' >"$mnt/m.vtu"
  rc=0
  "$IVMESH" mesh "$tmp/p33.nrrd" --iso 0 --tol 0 --out "$mnt/m.vtu" --base64 --quiet 2>"$tmp/err" || rc=$?
  [ "$rc" -eq 3 ] || { cat "$tmp/err" >&2; fail "mesh on a full disk: exit $rc, expected 3"; }
  [ "$(cat "$mnt/m.vtu")" = earlier ] || fail "the earlier m.vtu changed after a failed write"
  left=$(find "$mnt" -name '.*.tmp.*' | wc -l)
  [ "$left" -eq 0 ] || fail "a failed write left $left temporary files"
  echo "ok: disk full during mesh: $(cat "$tmp/err")"
else
  echo "skip: disk-full case (needs root and a tmpfs mount)"
fi
echo "safe writes: all ok"
