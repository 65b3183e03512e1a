// Base64 (RFC 4648) for VTU inline binary data.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ivmesh {

// Appends the encoding of [data, data+n) to `out`, with '=' padding.
void base64_encode_append(std::string& out, const void* data, size_t n);

// Decodes `text`, skipping whitespace. Padding ('=') ends a quartet and decoding then resumes with a
// fresh quartet, so independently encoded segments laid end to end (as VTK writes a header and its
// data) decode to their concatenation. Returns false on a character outside the alphabet or a
// dangling single character.
bool base64_decode(std::string_view text, std::vector<uint8_t>& out);

}  // namespace ivmesh
