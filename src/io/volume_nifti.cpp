// NIfTI-1 reader: .nii (single file, magic "n+1") and .nii.gz. The 348-byte header is read in
// either byte order (detected by sizeof_hdr == 348). dim[0] may be 1..7 but axes beyond the third
// must have size 1. datatype: 2 uint8, 4 int16, 8 int32, 16 float32, 64 float64, 256 int8,
// 512 uint16, 768 uint32. Samples start at vox_offset; scl_slope/scl_inter are applied when the
// slope is finite, non-zero and not the identity (1, 0).
// Geometry (ivmesh keeps the file's world frame, NIfTI's RAS+, and does not convert it):
//   sform_code > 0: the affine srow_x/y/z; spacing = column lengths, direction = unit columns,
//                   origin = the translation column;
//   else qform_code > 0: the quaternion (b, c, d, qfac = pixdim[0]) with spacing = |pixdim[1..3]|
//                   and origin = qoffset;
//   else: spacing = |pixdim[1..3]|, identity direction, origin 0.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "io/volume_detail.hpp"

namespace ivmesh::detail {

namespace {

class Header {
 public:
  Header(const std::vector<uint8_t>& b, bool swap) : b_(b), swap_(swap) {}
  template <class T>
  T get(size_t off) const {
    uint8_t t[sizeof(T)];
    std::memcpy(t, b_.data() + off, sizeof(T));
    if (swap_) std::reverse(t, t + sizeof(T));
    T v;
    std::memcpy(&v, t, sizeof(T));
    return v;
  }
  int16_t i16(size_t off) const { return get<int16_t>(off); }
  int32_t i32(size_t off) const { return get<int32_t>(off); }
  float f32(size_t off) const { return get<float>(off); }

 private:
  const std::vector<uint8_t>& b_;
  bool swap_;
};

std::optional<SampleType> nifti_type(int code) {
  switch (code) {
    case 2: return SampleType::u8;
    case 4: return SampleType::i16;
    case 8: return SampleType::i32;
    case 16: return SampleType::f32;
    case 64: return SampleType::f64;
    case 256: return SampleType::i8;
    case 512: return SampleType::u16;
    case 768: return SampleType::u32;
    default: return std::nullopt;
  }
}

std::string fmt(double d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", d);
  return buf;
}

}  // namespace

Volume read_nifti(const std::string& path, const VolumeReadOptions& o, bool gzipped, VolumeFileInfo& info) {
  const uint64_t size = file_size(path);
  std::unique_ptr<ByteSource> src =
      gzipped ? inflate_source(path, 0, ZFormat::auto_detect) : file_source(path, 0, size);
  std::vector<uint8_t> raw(348);
  const size_t got = src->read(raw.data(), raw.size());
  if (got < 348)
    throw input_error(path + ": not a NIfTI-1 file (header is truncated: " + std::to_string(got) + " of 348 bytes" +
                      (src->truncated() ? ", compressed data cut off)" : ")"));
  int32_t sizeof_hdr = 0;
  std::memcpy(&sizeof_hdr, raw.data(), 4);
  bool swap = false;
  if (sizeof_hdr != 348) {
    const int32_t swapped = int32_t(__builtin_bswap32(uint32_t(sizeof_hdr)));
    if (swapped == 348) swap = true;
    else if (sizeof_hdr == 540 || swapped == 540)
      throw input_error(path + ": NIfTI-2 files are not supported (NIfTI-1 only)");
    else
      throw input_error(path + ": not a NIfTI-1 file (sizeof_hdr is not 348)");
  }
  const Header h(raw, swap);
  const bool file_big = host_is_little() == swap;  // the file's byte order
  const char* magic = reinterpret_cast<const char*>(raw.data() + 344);
  if (std::memcmp(magic, "ni1\0", 4) == 0)
    throw input_error(path + ": NIfTI-1 header/image pairs (.hdr/.img, magic ni1) are not supported");
  if (std::memcmp(magic, "n+1\0", 4) != 0)
    throw input_error(path + ": not a NIfTI-1 file (magic is not \"n+1\")");

  const int ndim = h.i16(40);
  if (ndim < 1 || ndim > 7)
    throw input_error(path + ": NIfTI dim[0] = " + std::to_string(ndim) + " is not in 1..7");
  Volume v;
  v.dims = {1, 1, 1};
  for (int a = 1; a <= ndim; ++a) {
    const int d = h.i16(40 + 2 * a);
    if (a <= 3) {
      v.dims[a - 1] = d;
    } else if (d != 1) {
      if (d <= 0)
        throw input_error(path + ": NIfTI dim[" + std::to_string(a) + "] = " + std::to_string(d) + " is not positive");
      throw input_error(path + ": NIfTI image has dim[" + std::to_string(a) + "] = " + std::to_string(d) +
                        " (4-D or vector data is not supported; 3-D scalar volumes only)");
    }
  }
  const int datatype = h.i16(70);
  const auto type = nifti_type(datatype);
  if (!type)
    throw input_error(path + ": unsupported NIfTI datatype " + std::to_string(datatype) +
                      " (supported: 2 uint8, 4 int16, 8 int32, 16 float32, 64 float64, 256 int8, 512 uint16, 768 uint32)");
  const uint64_t n = checked_sample_count(v.dims, *type, path, o.max_memory_bytes);
  const uint64_t bytes = n * sample_size(*type);
  v.sample_type = sample_type_name(*type);

  float pixdim[8];
  for (int i = 0; i < 8; ++i) pixdim[i] = h.f32(76 + 4 * i);
  const float vox_offset = h.f32(108);
  if (!std::isfinite(vox_offset) || vox_offset < 348 || vox_offset > 1e9f || vox_offset != std::floor(vox_offset))
    throw input_error(path + ": NIfTI vox_offset " + fmt(vox_offset) + " is invalid (expected a whole number >= 348)");
  const float slope = h.f32(112), inter = h.f32(116);
  const int qform_code = h.i16(252), sform_code = h.i16(254);

  auto pixdim_spacing = [&]() {
    for (int a = 0; a < 3; ++a) {
      const double s = std::fabs(double(pixdim[a + 1]));
      if (!std::isfinite(s) || !(s > 0))
        throw input_error(path + ": NIfTI pixdim[" + std::to_string(a + 1) + "] = " + fmt(pixdim[a + 1]) +
                          " is not a positive spacing");
      v.spacing[a] = s;
    }
  };
  if (sform_code > 0) {
    Mat3 m{};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[r][c] = h.f32(280 + 16 * r + 4 * c);
      v.origin[r] = h.f32(280 + 16 * r + 12);
      if (!std::isfinite(v.origin[r])) throw input_error(path + ": NIfTI sform has a non-finite offset");
    }
    v.spacing = normalize_columns(m, path, "NIfTI sform");
    v.direction = m;
    info.space = "RAS (sform)";
  } else if (qform_code > 0) {
    pixdim_spacing();
    double b = h.f32(256), c = h.f32(260), d = h.f32(264);
    for (int r = 0; r < 3; ++r) v.origin[r] = h.f32(268 + 4 * r);
    if (!std::isfinite(b) || !std::isfinite(c) || !std::isfinite(d) || !std::isfinite(v.origin[0]) ||
        !std::isfinite(v.origin[1]) || !std::isfinite(v.origin[2]))
      throw input_error(path + ": NIfTI qform has non-finite numbers");
    double a = 1.0 - (b * b + c * c + d * d);
    if (a < 1e-7) {  // as nifti1_io: renormalize (b, c, d), a = 0
      const double l = std::sqrt(b * b + c * c + d * d);
      if (l > 0) b /= l, c /= l, d /= l;
      a = 0;
    } else {
      a = std::sqrt(a);
    }
    const double qfac = pixdim[0] < 0 ? -1.0 : 1.0;
    Mat3 R{{{a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
            {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
            {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}}};
    for (int r = 0; r < 3; ++r) R[r][2] *= qfac;
    normalize_columns(R, path, "NIfTI qform");
    v.direction = R;
    info.space = "RAS (qform)";
  } else {
    pixdim_spacing();
    info.space = "";
  }

  info.format = "nifti1";
  info.encoding = gzipped ? "gzip" : "raw";
  info.endian = sample_size(*type) > 1 && file_big ? "big" : "little";
  info.data_file = path;
  info.data_offset = uint64_t(vox_offset);
  if (!gzipped) {
    const std::string what = std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                             std::to_string(v.dims[2]) + " " + v.sample_type;
    check_data_range(path, path, uint64_t(vox_offset), bytes, what);
    src = file_source(path, uint64_t(vox_offset), bytes);
  } else {
    skip_bytes(*src, uint64_t(vox_offset) - 348, path, "NIfTI extension bytes before vox_offset");
  }
  read_samples(*src, v, *type, file_big, path);
  if (std::isfinite(slope) && slope != 0 && !(slope == 1 && inter == 0)) {
    const float in = std::isfinite(inter) ? inter : 0.0f;
    for (float& x : v.data) x = float(double(x) * double(slope) + double(in));
  }
  return v;
}

}  // namespace ivmesh::detail
