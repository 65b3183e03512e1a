#!/usr/bin/env bash
# tools/test.sh [STAGE...]   (.ci/run runs it with no arguments: every stage, in this order)
#   --normal     install what is missing, build build/ (Release) and run the whole ctest suite
#   --sanitize   build build-asan/ with IVMESH_SANITIZE (AddressSanitizer + UBSan, no recovery) and
#                run the reader, writer, checker and mesher tests there (ctest -E drops the Vulkan,
#                reference-kernel, synth and quality unit tests and the benchmarks); any sanitizer
#                report fails (halt_on_error, leaks detected)
#   --fuzz [S]   tools/fuzz.sh all S: every libFuzzer target for S seconds (default 30)
#   --soak [N]   tools/soak.sh --count N (default 200) with a fresh seed (printed), on build/
# Each stage prints its wall time; the script stops at the first failing stage.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${IVMESH_JOBS:-$(nproc)}
stages=() fuzz_secs=30 soak_count=200
while [ $# -gt 0 ]; do
  case "$1" in
    --normal|--sanitize) stages+=("${1#--}"); shift ;;
    --fuzz) stages+=(fuzz); shift; if [[ "${1:-}" =~ ^[0-9]+$ ]]; then fuzz_secs=$1; shift; fi ;;
    --soak) stages+=(soak); shift; if [[ "${1:-}" =~ ^[0-9]+$ ]]; then soak_count=$1; shift; fi ;;
    *) sed -n '2,11p' "$0" >&2; exit 2 ;;
  esac
done
[ ${#stages[@]} -gt 0 ] || stages=(normal sanitize fuzz soak)

# Test-only readers and tools on top of the build's packages (demo.sh does without them): VTK's VTU
# and PLY readers, dolfinx for the XDMF Poisson test (about 200 packages), h5py for meshio's XDMF
# reader (the meshio round trip), dpkg-dev for cpack.
bash tools/install_deps.sh python3-vtk9 python3-dolfinx python3-h5py dpkg-dev

# The sanitized subset: everything except these (their code is not a reader, writer, checker or
# mesher, or it is the GPU driver's, whose leaks are not ours; cli.soak_regressions meshes millions
# of tets, minutes under ASan, and replays soak cases the soak stage covers on the normal build;
# the 129³ analytic tolerance sweep runs the mesher code the adaptive phantom test covers, twelve
# times over; the spectrum of the whole CT head is the small spectrum tests' code on 7 M cells;
# the hex pillowing tests mesh the torus 33³ and the phantom 65³ three times each and the phantom
# 129³ once, code the small hex tests run; the frog's labels mesh is the small labels tests' code on
# 4 M tets; denoising the CT head's upper half is the small denoise tests' code on 3.5 M samples,
# then two bone meshes; the labels improvement test improves two 40³ meshes, code the 24³
# thread-identity test and cli.labels run).
SAN_EXCLUDE='^vulkan|^cli.vulkan|^ref::|^ref kernels|^synth:|^quality:|bench|soak_regressions|^adaptive sphere|^spectrum: the CT|^hex: pillowing and smoothing|^labels: the frog|^denoise: the CT|^labels: improvement keeps'

stage_normal() {
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j "$jobs"
  ctest --test-dir build --output-on-failure -j "$jobs"
}
stage_sanitize() {
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIVMESH_SANITIZE=ON >/dev/null
  cmake --build build-asan -j "$jobs"
  IVMESH_SANITIZED=1 ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -E "$SAN_EXCLUDE"
}
stage_fuzz() { IVMESH_JOBS=$jobs bash tools/fuzz.sh all "$fuzz_secs"; }
# The soak fails on crashes, hangs, broken refusals, unreadable output and invalid meshes (the last
# known invalid tet mesh, seed 32417, is fixed and replayed by tests/cli/soak_regressions.sh).
stage_soak() { IVMESH_JOBS=$jobs IVMESH_SOAK_BUILD=build bash tools/soak.sh --count "$soak_count"; }

total=$SECONDS
for s in "${stages[@]}"; do
  echo "==== test.sh: $s"
  t=$SECONDS
  "stage_$s"
  echo "==== test.sh: $s passed in $((SECONDS - t))s"
done
echo "==== test.sh: all stages (${stages[*]}) passed in $((SECONDS - total))s"
