// Volume readers (raw, NRRD .nrrd/.nhdr, MetaImage .mhd/.mha, NIfTI-1 .nii/.nii.gz), chosen by
// extension and checked by content. Samples are converted to float. Every fault is an input Error
// naming the file and the fault; nothing is allocated before the header's size is validated.
//
// World frame: ivmesh keeps the file's own world frame. NRRD's `space` (e.g. right-anterior-superior
// or left-posterior-superior), MetaImage's AnatomicalOrientation and NIfTI's RAS+ frame are recorded
// in VolumeFileInfo::space but never converted: origin and direction are exactly what the file says
// (NIfTI: from the sform if sform_code > 0, else from the qform if qform_code > 0, else pixdim only).
//
// Sizes: dims must be positive, their product must not overflow, and the float volume
// (4 bytes a sample) must fit `max_memory_bytes` (default: half the physical memory). Uncompressed
// data is checked against the file size before anything is allocated; compressed data is inflated
// only up to the expected byte count (a stream that ends short is an error, extra data is ignored).
// NaN/Inf samples are refused (count and first index in the message) unless `nan_as` is given.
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

// What the header said beyond the Volume itself (for `ivmesh info`).
struct VolumeFileInfo {
  std::string format;        // "raw", "nrrd", "metaimage", "nifti1"
  std::string encoding;      // "raw", "gzip" (NRRD, .nii.gz, .raw.gz), "zlib" (MetaImage CompressedData)
  std::string endian;        // "little" or "big" (as stored; "little" for 1-byte types)
  std::string space;         // NRRD `space`, MetaImage AnatomicalOrientation, NIfTI "RAS (sform|qform)"
  std::string data_file;     // where the samples came from (the file itself when attached)
  uint64_t data_offset = 0;  // byte offset of the samples (or of the compressed stream) in data_file
  uint64_t replaced_nonfinite = 0;  // samples replaced through nan_as
};

Volume read_volume(const std::string& path, const VolumeReadOptions& options = {});
Volume read_volume(const std::string& path, const VolumeReadOptions& options, VolumeFileInfo* info);

// The memory bound used when options.max_memory_bytes is 0: half of physical memory.
uint64_t default_max_memory_bytes();

}  // namespace ivmesh
