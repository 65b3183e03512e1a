// The input options shared by every subcommand that reads a volume (info, mesh, bench, ...):
// --raw, --dims, --type, --endian, --spacing, --header-bytes, --nan-as, --max-memory.
#pragma once
#include <vector>

#include "cli.hpp"
#include "io/volume_reader.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> volume_option_specs();
// Usage Errors name the option; raw options without --raw on a non-.raw file are accepted and
// only used when the file is read as raw.
VolumeReadOptions volume_options_from(const Args& args);
// Parses a byte count with an optional K/M/G/T suffix (powers of 1024), e.g. "512M".
uint64_t parse_byte_size(const std::string& text, const std::string& what);

}  // namespace ivmesh::cli
