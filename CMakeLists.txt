cmake_minimum_required(VERSION 3.25)
project(ivmesh VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)

option(IVMESH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(IVMESH_TESTS "Build the test suite" ON)

add_compile_options(-Wall -Wextra)
if(IVMESH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# The library: every .cpp under src/ (one responsibility per file; folders follow DESIGN.md §1).
file(GLOB_RECURSE IVMESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
add_library(ivmesh_lib STATIC ${IVMESH_SOURCES})
set_target_properties(ivmesh_lib PROPERTIES OUTPUT_NAME ivmesh EXPORT_NAME ivmesh)
target_include_directories(ivmesh_lib PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ivmesh>)
target_link_libraries(ivmesh_lib PUBLIC ZLIB::ZLIB nlohmann_json::nlohmann_json Threads::Threads)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/version.cpp PROPERTIES
  COMPILE_DEFINITIONS IVMESH_VERSION="${PROJECT_VERSION}")
# HDF5 (Debian's serial libhdf5-dev) holds the heavy data of XDMF output, the format dolfinx reads.
# Only src/io/mesh_xdmf.cpp sees its headers, so the rest of the library stays HDF5-free. FindHDF5
# needs the C language.
enable_language(C)
set(HDF5_PREFER_PARALLEL OFF)
find_package(HDF5 REQUIRED COMPONENTS C)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/io/mesh_xdmf.cpp PROPERTIES
  INCLUDE_DIRECTORIES "${HDF5_C_INCLUDE_DIRS};${HDF5_INCLUDE_DIRS}" COMPILE_DEFINITIONS "${HDF5_C_DEFINITIONS}")
target_link_libraries(ivmesh_lib PRIVATE ${HDF5_C_LIBRARIES})
# libpng (Debian libpng-dev) encodes the slice pictures (ivmesh slice, mesh --preview); only
# src/pictures/png_writer.cpp includes it.
find_package(PNG REQUIRED)
target_link_libraries(ivmesh_lib PRIVATE PNG::PNG)
# The reference kernels (octree/ref, preprocess/ref) must match the shaders bit for bit: no FMA
# contraction there (nor in the Jacobi eigen-solve of core/qef.cpp, which the qef_solve twin shares).
file(GLOB_RECURSE IVMESH_REF_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/octree/ref/*.cpp)
list(APPEND IVMESH_REF_SOURCES ${CMAKE_SOURCE_DIR}/src/core/qef.cpp)
set_source_files_properties(${IVMESH_REF_SOURCES} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# The filter twins' row loops select between computed values (flushes, exp_neg's cut-off); GCC
# vectorizes them only when FP operations may be assumed not to trap, which changes no value.
file(GLOB_RECURSE IVMESH_FILTER_REF_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/preprocess/ref/*.cpp)
set_source_files_properties(${IVMESH_FILTER_REF_SOURCES} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math")
# The contour spectrum's AVX-512, AVX2 and SSE2 paths give the same bits: no FMA contraction. Its
# square roots (of sums of squares, never negative) vectorize only without errno, its first-bin
# loop only where FP operations may be assumed not to trap; neither changes a value.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/preprocess/spectrum.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")

# ---- Vulkan compute backend (DESIGN §2): host/ layer + shaders/ --------------------------------
# host/*.cpp is built into the library with the Vulkan headers and the repository root as PRIVATE
# include paths, so src/ headers stay Vulkan-free. libvulkan is not linked: host/context.cpp
# dlopen-s the loader at run time (no loader = a device Error and, with --backend auto, the CPU
# path). shaders/*.comp are compiled by glslangValidator at build time (a shader that does not
# compile fails the build) and embedded as uint32 arrays by cmake/EmbedShaders.cmake.
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
include(${CMAKE_SOURCE_DIR}/cmake/EmbedShaders.cmake)
file(GLOB IVMESH_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.cpp)
file(GLOB IVMESH_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
target_sources(ivmesh_lib PRIVATE ${IVMESH_HOST_SOURCES})
target_include_directories(ivmesh_lib PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(ivmesh_lib PRIVATE Vulkan::Headers ${CMAKE_DL_LIBS})
ivmesh_embed_shaders(ivmesh_lib ${IVMESH_SHADER_SOURCES})
# ---- end of the Vulkan block -------------------------------------------------------------------

# The CLI: tools/main.cpp plus one file per subcommand (tools/cmd_*.cpp).
file(GLOB IVMESH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/*.cpp)
add_executable(ivmesh ${IVMESH_CLI_SOURCES})
target_include_directories(ivmesh PRIVATE ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(ivmesh PRIVATE ivmesh_lib)

if(IVMESH_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  add_library(catch_main STATIC ${CMAKE_SOURCE_DIR}/tests/catch_main.cpp)
  target_link_libraries(catch_main PUBLIC Catch2::Catch2)
  file(GLOB IVMESH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
  # huge_pages.cpp: the program's operator new (tools/huge_pages.cpp), so the suite allocates as
  # ivmesh does and its own tests can check it.
  add_executable(ivmesh_tests ${IVMESH_TEST_SOURCES} ${CMAKE_SOURCE_DIR}/tools/huge_pages.cpp)
  target_include_directories(ivmesh_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/tools)
  target_link_libraries(ivmesh_tests PRIVATE ivmesh_lib catch_main)
  target_compile_definitions(ivmesh_tests PRIVATE
    IVMESH_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    IVMESH_BINARY="$<TARGET_FILE:ivmesh>")
  add_dependencies(ivmesh_tests ivmesh)
  catch_discover_tests(ivmesh_tests
    PROPERTIES ENVIRONMENT "IVMESH_BINARY=$<TARGET_FILE:ivmesh>")
  # End-to-end CLI tests: each tests/cli/*.sh is one ctest, run with the built binary.
  file(GLOB IVMESH_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cli/*.sh)
  foreach(t ${IVMESH_CLI_TESTS})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME cli.${name} COMMAND bash ${t})
    set_tests_properties(cli.${name} PROPERTIES
      ENVIRONMENT "IVMESH=$<TARGET_FILE:ivmesh>;SHARED=${CMAKE_SOURCE_DIR}/../shared;SRC=${CMAKE_SOURCE_DIR}"
      SKIP_RETURN_CODE 77)
  endforeach()
endif()

# ---- The Python module (python/, DESIGN §1): built when pybind11 is found (Debian pybind11-dev,
# python3-dev), not under the sanitizers or the fuzzer (the extension would need their runtimes
# preloaded into python). Debian's pybind11 and numpy belong to /usr/bin/python3, so that
# interpreter is preferred over whichever python3 comes first in PATH (a pyenv shim, say).
option(IVMESH_PYTHON "Build the Python module when pybind11 is found" ON)
if(IVMESH_PYTHON AND NOT IVMESH_SANITIZE AND NOT IVMESH_FUZZ)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    set_target_properties(ivmesh_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(ivmesh_lib PRIVATE -fno-semantic-interposition)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 not found: no Python module (apt-get install pybind11-dev python3-dev)")
  endif()
endif()

# ---- Install and package: `cmake --install build [--prefix P]` installs the CLI, the static library
# with its headers (under include/ivmesh, e.g. #include "extract/mesher.hpp") and a CMake package
# (find_package(ivmesh) gives ivmesh::ivmesh); `cpack --config build/CPackConfig.cmake` builds a .deb.
include(CMakePackageConfigHelpers)
set(IVMESH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ivmesh)
install(TARGETS ivmesh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ivmesh_lib EXPORT ivmeshTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ivmesh
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT ivmeshTargets NAMESPACE ivmesh:: DESTINATION ${IVMESH_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/ivmeshConfig.cmake.in
  ${CMAKE_BINARY_DIR}/ivmeshConfig.cmake INSTALL_DESTINATION ${IVMESH_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ivmeshConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ivmeshConfig.cmake ${CMAKE_BINARY_DIR}/ivmeshConfigVersion.cmake
        DESTINATION ${IVMESH_CMAKE_DIR})
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_CONTACT "ivmesh developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "volumetric images to tetrahedral, hexahedral and surface FE meshes")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the run-time libraries (zlib, HDF5) from dpkg-shlibdeps
include(CPack)
# ---- end of the install block ------------------------------------------------------------------

# ---- Hardening: fuzz targets and the soak helper (owned by the hardening work; see tools/fuzz.sh,
# tools/soak.sh) ------------------------------------------------------------------------------------
# ivmesh_soak_volume (tools/soak/make_volume.cpp) writes a random smoothed-noise NRRD from a seed and
# prints the mesh parameters chosen for it; tools/soak.sh drives it.
add_executable(ivmesh_soak_volume ${CMAKE_SOURCE_DIR}/tools/soak/make_volume.cpp)
target_link_libraries(ivmesh_soak_volume PRIVATE ivmesh_lib)
# IVMESH_FUZZ=ON (with clang; tools/fuzz.sh sets it up in build-fuzz): the library is compiled with
# -fsanitize=fuzzer-no-link,address,undefined and each fuzz/fuzz_*.cpp becomes a libFuzzer target
# (fuzz/seeds.cpp becomes ivmesh_fuzz_seeds, which writes the seed corpora).
option(IVMESH_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(IVMESH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IVMESH_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  set(IVMESH_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(ivmesh_lib PRIVATE -fsanitize=fuzzer-no-link ${IVMESH_FUZZ_SAN})
  target_link_options(ivmesh_lib INTERFACE -fsanitize=address,undefined)
  file(GLOB IVMESH_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(f ${IVMESH_FUZZ_TARGETS})
    get_filename_component(name ${f} NAME_WE)
    add_executable(${name} ${f})
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/fuzz)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${IVMESH_FUZZ_SAN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer ${IVMESH_FUZZ_SAN})
    target_link_libraries(${name} PRIVATE ivmesh_lib)
  endforeach()
  add_executable(ivmesh_fuzz_seeds ${CMAKE_SOURCE_DIR}/fuzz/seeds.cpp)
  target_compile_options(ivmesh_fuzz_seeds PRIVATE ${IVMESH_FUZZ_SAN})
  target_link_libraries(ivmesh_fuzz_seeds PRIVATE ivmesh_lib)
endif()
# ---- end of the hardening block ----------------------------------------------------------------
