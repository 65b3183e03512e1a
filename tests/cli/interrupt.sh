#!/usr/bin/env bash
# Safe interruption: SIGINT or SIGTERM during a real write (a 256 MB raw phantom, and a mesh of
# millions of tets as ASCII MSH) removes the temporary file and exits 130 or 143 with one line on
# stderr; nothing is left under the output name or as a hidden temporary, and an earlier file
# under that name is untouched. The signal is sent once the temporary holds data, i.e. mid-write.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup interrupt
set -m  # job control: background jobs do not ignore SIGINT

# Runs ivmesh "$@" in the background and sends $1 once the temporary of $2 has data in it (the first
# 1 MiB buffer went out: the write is under way). 0 when the signal went in, 1 when the run ended
# first (a fast machine; the caller tries again).
signal_mid_write() {
  local sig=$1 base
  base=$(basename "$2")
  shift 2
  "$IVMESH" "$@" > /dev/null 2> "$tmp/err.txt" &
  pid=$!
  for _ in $(seq 1 60000); do  # up to 20 minutes (a sanitizer build computes slowly)
    if [ -n "$(find "$tmp" -maxdepth 1 -name ".$base.tmp.*" -size +0 2> /dev/null)" ]; then
      kill -s "$sig" "$pid"
      return 0
    fi
    kill -0 "$pid" 2> /dev/null || return 1
    sleep 0.02
  done
  return 1
}

# Checks the exit code ($3), the one line (after the progress lines of the stages that finished),
# and that the folder holds exactly what it held before.
interrupt_during_write() {
  local sig=$1 out=$2 want=$3 what=$4
  shift 4
  local before rc=0 try
  before=$(ls -a "$tmp" | sort)
  for try in 1 2 3; do
    signal_mid_write "$sig" "$out" "$@" && break
    wait "$pid" || true
    rm -f "$out" "${out%.*}.json"
    [ "$try" = 3 ] && { fail "$what: three runs ended before the signal could reach their write"; return; }
  done
  wait "$pid" || rc=$?
  [ "$rc" = "$want" ] || fail "$what: exit $rc after SIG$sig, expected $want ($(cat "$tmp/err.txt"))"
  [ "$(messages "$tmp/err.txt" | wc -l)" = 1 ] && messages "$tmp/err.txt" | grep -q "^ivmesh: .*SIG$sig" ||
    fail "$what: expected one 'ivmesh: ... SIG$sig' line, got: $(cat "$tmp/err.txt")"
  rm -f "$tmp/err.txt"
  [ "$(ls -a "$tmp" | sort)" = "$before" ] || fail "$what: the folder changed: $(ls -a "$tmp" | tr '\n' ' ')"
  echo "ok: $what: exit $rc, nothing left (try $try)"
}

"$IVMESH" phantom --size 17 --out "$tmp/p.nrrd" > /dev/null || { echo "FAIL: phantom exited $?"; exit 1; }
cp "$tmp/p.nrrd" "$tmp/p_before.nrrd"
interrupt_during_write INT "$tmp/p.nrrd" 130 "SIGINT during phantom over an earlier file" \
  phantom --size 400 --raw --out "$tmp/p.nrrd"
cmp -s "$tmp/p.nrrd" "$tmp/p_before.nrrd" || fail "the earlier p.nrrd changed"
interrupt_during_write TERM "$tmp/q.nrrd" 143 "SIGTERM during phantom to a new name" \
  phantom --size 400 --raw --out "$tmp/q.nrrd"

"$IVMESH" phantom --size 129 --out "$tmp/big.nrrd" > /dev/null || { echo "FAIL: phantom exited $?"; exit 1; }
MESH=(mesh "$tmp/big.nrrd" --iso 0 --tol 0 --no-improve --no-check --quiet)
interrupt_during_write INT "$tmp/m.msh" 130 "SIGINT during a mesh write" "${MESH[@]}" --out "$tmp/m.msh"
interrupt_during_write TERM "$tmp/m.msh" 143 "SIGTERM during a mesh write" "${MESH[@]}" --out "$tmp/m.msh" \
  --report "$tmp/m.json"
cli_finish
