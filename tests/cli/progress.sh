#!/usr/bin/env bash
# Progress on stderr (tools/progress_printer.*): when stderr is not a terminal, one line per
# finished stage, "[ivmesh] STAGE 100% N ms", for exactly the stages of the report's timings_ms;
# nothing with --quiet; --verbose adds counts; on a terminal (a pty here) the running stage's line
# is redrawn in place, at most 10 times a second, and an error starts a line of its own. Progress
# never reaches stdout: the stdout of --json commands stays one JSON object.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
cli_setup progress

"$IVMESH" phantom --size 33 -o "$tmp/p.nrrd" > /dev/null || fail "phantom exited $?"

# Not a terminal: one line per finished stage, the report's stages in pipeline order.
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 -o "$tmp/m.vtu" --report "$tmp/r.json" > "$tmp/out" 2> "$tmp/err" ||
  fail "mesh exited $?: $(cat "$tmp/err")"
"$PY" - "$tmp/err" "$tmp/r.json" "$tmp/out" <<'PYCODE' || fail "stage lines: $(cat "$tmp/err")"
import json, re, sys
err, report, out = open(sys.argv[1]).read(), json.load(open(sys.argv[2])), open(sys.argv[3]).read()
lines = err.splitlines()
pat = re.compile(r"^\[ivmesh\] (\w+) +100% +\d+ ms$")
assert all(pat.match(l) for l in lines), lines
stages = [pat.match(l).group(1) for l in lines]
order = ["read", "classify", "octree", "select", "subdivide", "extract", "untangle", "quality_before",
         "improve", "quality_after", "transform", "check", "write"]
assert stages == order, stages
assert set(stages) == set(report["timings_ms"]), (stages, sorted(report["timings_ms"]))
assert "\r" not in err and "[ivmesh]" not in out and out.startswith("ivmesh mesh:"), out
PYCODE
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 --element hex -o "$tmp/h.vtu" 2> "$tmp/err" > /dev/null || fail "hex exited $?"
grep -q '^\[ivmesh\] well_composed  *100%' "$tmp/err" || fail "hex: no well_composed line: $(cat "$tmp/err")"

# --quiet: nothing at all; --verbose: counts; both: a usage error.
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 -o "$tmp/q.vtu" --quiet > "$tmp/out" 2> "$tmp/err" || fail "--quiet exited $?"
[ ! -s "$tmp/err" ] && [ ! -s "$tmp/out" ] || fail "--quiet printed: $(cat "$tmp/out" "$tmp/err")"
"$IVMESH" mesh "$tmp/p.nrrd" --iso 0 -o "$tmp/v.vtu" --verbose > /dev/null 2> "$tmp/err" || fail "--verbose exited $?"
grep -Eq '^\[ivmesh\] extract +100% +[0-9]+ ms  .*sign_change_edges [0-9]+.*, tets [0-9]+' "$tmp/err" ||
  fail "--verbose: no counts on the extract line: $(cat "$tmp/err")"
grep -Eq '^\[ivmesh\] read +100% +[0-9]+ ms  samples 35937$' "$tmp/err" || fail "--verbose: read line: $(grep read "$tmp/err")"
cmp -s "$tmp/q.vtu" "$tmp/v.vtu" && cmp -s "$tmp/q.vtu" "$tmp/m.vtu" || fail "progress changed the mesh file"
rc=0; "$IVMESH" mesh "$tmp/p.nrrd" --iso 0 -o "$tmp/x.vtu" --quiet --verbose > /dev/null 2> "$tmp/err" || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && grep -q 'contradict' "$tmp/err" || fail "--quiet --verbose: exit $rc, $(cat "$tmp/err")"

# check and improve print their stages too; stdout of every --json command is one JSON object.
"$IVMESH" check "$tmp/m.vtu" --volume "$tmp/p.nrrd" --iso 0 --json > "$tmp/check.json" 2> "$tmp/check.err" || fail "check exited $?"
[ "$(grep -c '^\[ivmesh\] ' "$tmp/check.err")" = 2 ] && grep -q '^\[ivmesh\] check ' "$tmp/check.err" ||
  fail "check: expected read and check lines: $(cat "$tmp/check.err")"
"$IVMESH" check "$tmp/m.vtu" --json --quiet > /dev/null 2> "$tmp/err" && [ ! -s "$tmp/err" ] || fail "check --quiet: $(cat "$tmp/err")"
"$IVMESH" improve "$tmp/m.vtu" "$tmp/i.vtu" --volume "$tmp/p.nrrd" --iso 0 > /dev/null 2> "$tmp/err" || fail "improve exited $?"
[ "$(sed -n 's/^\[ivmesh\] \([a-z_]*\) .*/\1/p' "$tmp/err" | tr '\n' ' ')" = "read improve check write " ] ||
  fail "improve stages: $(cat "$tmp/err")"
"$IVMESH" info "$tmp/p.nrrd" --json > "$tmp/info.json" 2> /dev/null || fail "info exited $?"
"$IVMESH" spectrum "$tmp/p.nrrd" --json > "$tmp/spectrum.json" 2> /dev/null || fail "spectrum exited $?"
"$IVMESH" bench --phantom 17 --json > "$tmp/bench.json" 2> /dev/null || fail "bench exited $?"
for f in check info spectrum bench; do
  "$PY" -c 'import json, sys; j = json.load(open(sys.argv[1])); assert isinstance(j, dict)' "$tmp/$f.json" ||
    fail "$f --json: stdout is not one JSON object: $(head -c 300 "$tmp/$f.json")"
done

# A terminal: stderr on a pty, stdout to a file.
"$PY" - "$IVMESH" "$tmp" <<'PYCODE' || fail "terminal progress"
import os, re, subprocess, sys, time
ivmesh, tmp = sys.argv[1], sys.argv[2]

def on_pty(*args):
    master, slave = os.openpty()
    with open(os.path.join(tmp, "tty.out"), "w") as out:
        t0 = time.monotonic()
        p = subprocess.Popen([ivmesh, *args], stdout=out, stderr=slave, stdin=subprocess.DEVNULL)
        os.close(slave)
        data = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # EIO: the child closed the pty
                break
            if not chunk:
                break
            data += chunk
        rc = p.wait()
        elapsed = time.monotonic() - t0
    os.close(master)
    return rc, data.decode(), open(os.path.join(tmp, "tty.out")).read(), elapsed

rc, err, out, elapsed = on_pty("mesh", os.path.join(tmp, "p.nrrd"), "--iso", "0", "-o", os.path.join(tmp, "t.vtu"))
assert rc == 0, (rc, err)
assert "[ivmesh]" not in out and out.startswith("ivmesh mesh:"), out
lines = err.replace("\r\n", "\n").split("\n")
assert lines[-1] == "", lines[-1]
finished = [l.split("\r")[-1] for l in lines[:-1]]
assert all(re.match(r"^\[ivmesh\] \w+ +100% +\d+ ms *$", l) for l in finished), finished
assert len(finished) == 13, finished
draws = [seg for l in lines for seg in l.split("\r") if seg]
running = [d for d in draws if re.match(r"^\[ivmesh\] \w+ +\d+% *$", d) and "100%" not in d]
assert running, draws
assert len(draws) <= 2 * len(finished) + 10 * elapsed + 1, (len(draws), elapsed)
# An error after some stages starts its own line.
rc, err, out, _ = on_pty("mesh", os.path.join(tmp, "p.nrrd"), "--iso", "0", "--backend", "vulkan", "--device", "57",
                         "-o", os.path.join(tmp, "e.vtu"))
assert rc == 3, (rc, err)
assert re.search(r"(^|\n)ivmesh: ", err.replace("\r\n", "\n")), repr(err)
PYCODE
cli_finish
