#!/usr/bin/env bash
# Install and consume: `cmake --install` of this build into a temporary prefix gives a working CLI
# and a CMake package; a tiny consumer project finds it with find_package(ivmesh), links
# ivmesh::ivmesh, meshes the bundled phantom and checks the mesh; the installed Python module
# imports and meshes; cpack builds a .deb holding them.
# Skipped under the sanitizers (the exported library would need the consumer built with them too)
# and without cmake or ninja.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.bash"
[ -z "${IVMESH_SANITIZED:-}" ] || { echo "skip: sanitized build"; exit 77; }
command -v cmake > /dev/null && command -v ninja > /dev/null || { echo "skip: cmake or ninja missing"; exit 77; }
cli_setup install_consume
build=$(dirname "$IVMESH")

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" 2>&1 || { cat "$tmp/install.log"; fail "cmake --install"; cli_finish; }
[ "$("$tmp/prefix/bin/ivmesh" --version)" = "$("$IVMESH" --version)" ] || fail "the installed ivmesh --version differs"
config=$(find "$tmp/prefix" -name ivmeshConfig.cmake | head -1)
[ -n "$config" ] || fail "no ivmeshConfig.cmake installed"
[ -f "$tmp/prefix/include/ivmesh/extract/mesher.hpp" ] || fail "headers not under include/ivmesh"

# The Python module, when this build has it: importable from the prefix's dist-packages.
if [ -d "$build/python/ivmesh" ]; then
  init=$(find "$tmp/prefix" -path '*dist-packages/ivmesh/__init__.py' | head -1)
  [ -n "$init" ] || fail "no ivmesh Python package installed"
  pyout=$(cd "$tmp" && PYTHONPATH=$(dirname "$(dirname "$init")") "$PY" -c '
import numpy as np, ivmesh
z, y, x = np.mgrid[:17, :17, :17]
m = ivmesh.mesh(5.0 - np.sqrt((x - 8.0)**2 + (y - 8.0)**2 + (z - 8.0)**2), iso=0)
print(ivmesh.__file__, ivmesh.__version__, ivmesh.check(m)["valid"])' 2>&1) || fail "import of the installed module: $pyout"
  echo "installed module: $pyout"
  [ "$pyout" = "$init $("$IVMESH" --version | cut -d' ' -f2) True" ] || fail "installed module: $pyout"
fi

mkdir "$tmp/consumer"
cat > "$tmp/consumer/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(ivmesh 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ivmesh::ivmesh)
CMAKE
cat > "$tmp/consumer/main.cpp" <<'CPP'
#include <cstdio>

#include "check/checker.hpp"
#include "core/version.hpp"
#include "extract/mesher.hpp"
#include "synth/phantom.hpp"

int main() {
  ivmesh::MeshParams p;  // interior of the phantom at iso 0, tets, the defaults
  const ivmesh::MeshResult r = ivmesh::mesh_volume(ivmesh::make_phantom(17), p);
  const bool valid = ivmesh::check_mesh(r.mesh)["valid"].get<bool>();
  std::printf("ivmesh %s: %zu tets, %s\n", ivmesh::version(), r.mesh.num_tets(), valid ? "valid" : "INVALID");
  return valid && r.mesh.num_tets() > 0 ? 0 : 1;
}
CPP
cmake -S "$tmp/consumer" -B "$tmp/consumer/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/consumer.log" 2>&1 &&
  cmake --build "$tmp/consumer/build" >> "$tmp/consumer.log" 2>&1 || { tail -30 "$tmp/consumer.log"; fail "consumer build"; cli_finish; }
out=$("$tmp/consumer/build/consumer") || fail "consumer exited $?: $out"
echo "$out" | grep -q "^ivmesh $("$IVMESH" --version | cut -d' ' -f2): [0-9]* tets, valid$" || fail "consumer printed: $out"
echo "consumer: $out"

# The .deb (CPack): the CLI, the library and the package config, and the run-time libraries in Depends.
if command -v dpkg-deb > /dev/null && command -v dpkg-shlibdeps > /dev/null; then
  cpack -G DEB -B "$tmp/pkg" --config "$build/CPackConfig.cmake" > "$tmp/cpack.log" 2>&1 || { tail -20 "$tmp/cpack.log"; fail "cpack"; }
  deb=$(ls "$tmp"/pkg/ivmesh_*.deb 2> /dev/null | head -1)
  [ -n "$deb" ] && dpkg-deb -c "$deb" > "$tmp/deb.txt" || fail "no .deb from cpack"
  for f in ./usr/bin/ivmesh libivmesh.a ivmeshConfig.cmake include/ivmesh/extract/mesher.hpp; do
    grep -qF "$f" "$tmp/deb.txt" || fail ".deb lacks $f"
  done
  if [ -d "$build/python/ivmesh" ]; then
    grep -qE 'dist-packages/ivmesh/_ivmesh[^ ]*\.so$' "$tmp/deb.txt" && grep -qF dist-packages/ivmesh/__init__.py "$tmp/deb.txt" ||
      fail ".deb lacks the Python module"
  fi
  dpkg-deb -f "$deb" Depends | grep -q zlib1g || fail ".deb Depends lacks zlib: $(dpkg-deb -f "$deb" Depends)"
else
  echo "skip: the .deb check (dpkg-deb/dpkg-shlibdeps missing)"
fi
cli_finish
