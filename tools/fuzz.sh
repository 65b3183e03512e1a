#!/usr/bin/env bash
# tools/fuzz.sh TARGET SECONDS   run one libFuzzer target (fuzz/fuzz_TARGET.cpp) for SECONDS
# tools/fuzz.sh all SECONDS      run every target in turn, SECONDS each
# tools/fuzz.sh --build          only build (build-fuzz/: clang, IVMESH_FUZZ=ON)
# tools/fuzz.sh --list           list the targets
#
# Builds with clang into build-fuzz/ (the library with -fsanitize=fuzzer-no-link,address,undefined),
# writes the seed corpora with ivmesh_fuzz_seeds (fuzz/seeds.cpp) into build-fuzz/seeds/TARGET, and
# runs the target over build-fuzz/corpus/TARGET (kept between runs, grown by the fuzzer) plus the
# seeds, with -max_total_time=SECONDS -rss_limit_mb=2048 -max_len=262144 -timeout=20 (seconds per input;
# IVMESH_FUZZ_TIMEOUT overrides it for runs at low priority on a busy machine). A crash, a
# sanitizer report, a leak, an out-of-memory or a slow input is a failure: the input is saved as
# build-fuzz/artifacts/TARGET/crash-* (or leak-*, oom-*, timeout-*) and the script exits 1.
# Turn each finding into a case in tests/test_fuzz_regressions.cpp (bytes inline) and fix it.
set -euo pipefail
cd "$(dirname "$0")/.."
B=build-fuzz
jobs=${IVMESH_JOBS:-2}

targets() { for f in fuzz/fuzz_*.cpp; do f=${f#fuzz/fuzz_}; echo "${f%.cpp}"; done; }

build() {
  if [ ! -f "$B/build.ninja" ]; then
    CXX=clang++ cmake -S . -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DIVMESH_FUZZ=ON -DIVMESH_TESTS=OFF >/dev/null
  fi
  local t=(ivmesh_fuzz_seeds)
  for n in $(targets); do t+=("fuzz_$n"); done
  cmake --build "$B" -j "$jobs" --target "${t[@]}"
  rm -rf "$B/seeds"
  "$B/ivmesh_fuzz_seeds" "$B/seeds"
}

run_one() {
  local name=$1 secs=$2
  [ -x "$B/fuzz_$name" ] || { echo "fuzz.sh: no target '$name' (have: $(targets | tr '\n' ' '))" >&2; return 2; }
  mkdir -p "$B/corpus/$name" "$B/artifacts/$name" "$B/seeds/$name"
  echo "== fuzz_$name for ${secs}s"
  local log="$B/artifacts/$name/last.log" rc=0
  local start=$SECONDS
  ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:allocator_may_return_null=1 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$B/fuzz_$name" "$B/corpus/$name" "$B/seeds/$name" \
      -max_total_time="$secs" -rss_limit_mb=2048 -max_len=262144 -timeout="${IVMESH_FUZZ_TIMEOUT:-20}" \
      -artifact_prefix="$B/artifacts/$name/" -print_final_stats=1 >"$log" 2>&1 || rc=$?
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)|^#[0-9]+ *DONE" "$log" | tr '\n' ' ' || true
  echo "(${name}: $((SECONDS - start))s wall, exit $rc)"
  if [ "$rc" -ne 0 ]; then
    echo "fuzz.sh: fuzz_$name FAILED (exit $rc); log $log, artifacts:" >&2
    ls "$B/artifacts/$name" >&2
    grep -m 40 -E "ERROR|SUMMARY|runtime error|#[0-9]+ 0x|Test unit written|==[0-9]+==" "$log" >&2 || tail -40 "$log" >&2
    return 1
  fi
}

case "${1:-}" in
  --list) targets ;;
  --build) build ;;
  ""|-h|--help) sed -n '2,5p' "$0"; exit 2 ;;
  *)
    secs=${2:?usage: tools/fuzz.sh TARGET SECONDS}
    build
    if [ "$1" = all ]; then
      fail=0
      for n in $(targets); do run_one "$n" "$secs" || fail=1; done
      exit $fail
    fi
    run_one "$1" "$secs"
    ;;
esac
