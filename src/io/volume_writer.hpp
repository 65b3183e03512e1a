// Volume writers: NRRD (attached, raw or gzip), used by `ivmesh phantom` and by tests that make
// files for the readers. The write is atomic (temporary file in the same folder, then rename).
#pragma once
#include <string>

#include "core/volume.hpp"

namespace ivmesh {

void write_nrrd(const std::string& path, const Volume& volume, bool gzip = true);

}  // namespace ivmesh
