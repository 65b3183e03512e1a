// The SPIR-V of shaders/*.comp, compiled by glslangValidator at build time and embedded by
// cmake/EmbedShaders.cmake (the definition is generated into the build tree).
#pragma once
#include <cstdint>
#include <span>
#include <string_view>

namespace ivmesh::host {

// The SPIR-V words of shaders/<name>.comp; empty when there is no such shader.
std::span<const uint32_t> shader_spirv(std::string_view name);

}  // namespace ivmesh::host
