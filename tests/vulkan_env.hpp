// Shared set-up of the Vulkan tests: Mesa's lavapipe (the CPU Vulkan device CI has through
// mesa-vulkan-drivers) unless the environment names a driver, and no forced device failure.
#pragma once
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>

#include "device/backend.hpp"

namespace ivmesh::test {

inline constexpr const char* k_lavapipe = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";

// True when a Vulkan device exists (lavapipe by default); sets the driver variables once. Warns
// (naming `what`, the comparison skipped) when there is none.
inline bool have_vulkan(const char* what) {
  static const bool have = [] {
    if (!std::getenv("VK_DRIVER_FILES") && !std::getenv("VK_ICD_FILENAMES") && std::filesystem::exists(k_lavapipe)) {
      setenv("VK_DRIVER_FILES", k_lavapipe, 1);
      setenv("VK_ICD_FILENAMES", k_lavapipe, 1);  // loaders older than 1.3.207
    }
    unsetenv("IVMESH_FORCE_DEVICE_FAILURE");
    return !list_devices().empty();
  }();
  if (!have) WARN("no Vulkan device: skipping the " << what);
  return have;
}

}  // namespace ivmesh::test
