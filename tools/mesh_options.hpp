// The region and element options of `mesh` and `compare` (--mode --iso --iso2 --below --element
// --outer --radius --no-topology --max-splits --no-improve) of `mesh`, `compare` and `bench`, parsed into
// MeshParams with one set of messages.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "cli.hpp"
#include "extract/mesher.hpp"

namespace ivmesh::cli {

std::vector<OptionSpec> mesh_option_specs();
// Throws usage Error for a missing or contradictory option; `command` names the subcommand.
// default_iso: the isovalue when --iso is not given (bench's phantom); without it --iso is required.
// The --tol values as given (one, or a comma list; the default when absent). Not validated.
std::vector<std::string> tol_list_from(const Args& args);
// A --size-field volume, refused (input Error) unless every value is a positive size.
std::shared_ptr<const Volume> checked_size_field(Volume field);
MeshParams mesh_params_from(const Args& args, const std::string& command, std::optional<double> default_iso = {});

}  // namespace ivmesh::cli
