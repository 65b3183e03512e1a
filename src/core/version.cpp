#include "core/version.hpp"

// IVMESH_VERSION is set for this file alone (CMakeLists.txt), so a version bump rebuilds one file.
#ifndef IVMESH_VERSION
#error "IVMESH_VERSION must be defined by the build"
#endif

namespace ivmesh {

const char* version() { return IVMESH_VERSION; }

}  // namespace ivmesh
