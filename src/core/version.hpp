// The ivmesh version (CMake's project VERSION), printed by `ivmesh --version` and in every JSON
// report so a result can be traced to the program that made it.
#pragma once

namespace ivmesh {

const char* version();

}  // namespace ivmesh
