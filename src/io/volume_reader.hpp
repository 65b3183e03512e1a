// Volume readers (raw, NRRD .nrrd/.nhdr, MetaImage .mhd/.mha, NIfTI-1 .nii/.nii.gz), chosen by
// extension and checked by content. Samples are converted to float. Every fault is an input Error
// naming the file and the fault; nothing is allocated before the header's size is validated.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "core/volume.hpp"

namespace ivmesh {

struct VolumeReadOptions {
  // Raw files only (required for .raw and any unknown extension when raw is forced):
  bool force_raw = false;                 // treat the file as raw whatever its extension
  std::array<int64_t, 3> raw_dims{0, 0, 0};
  std::string raw_type;                   // uint8|int8|uint16|int16|uint32|int32|float32|float64
  std::string raw_endian = "little";      // little|big
  std::array<double, 3> raw_spacing{1, 1, 1};
  uint64_t raw_header_bytes = 0;
  // All readers:
  std::optional<float> nan_as;            // replace NaN/Inf samples with this value; else refuse
  uint64_t max_memory_bytes = 0;          // 0: a default fraction of physical memory
};

Volume read_volume(const std::string& path, const VolumeReadOptions& options = {});

}  // namespace ivmesh
