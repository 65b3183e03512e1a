// The independent mesh checker (DESIGN §5; the JSON fields there are a contract). Runs on any
// in-memory Mesh; shares no code with the extractors it validates.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>

#include "core/mesh.hpp"
#include "core/volume.hpp"

namespace ivmesh {

struct CheckOptions {
  const Volume* volume = nullptr;  // with isovalues: report boundary vertices' iso distance
  std::optional<double> iso1, iso2;
  // Mesh coordinates are physical (as written); the checker maps them back to index space with the
  // volume's transform for iso distances.
};

// Runs every check; the returned JSON holds DESIGN §5's fields (valid, counts, inverted, ...).
nlohmann::json check_mesh(const Mesh& mesh, const CheckOptions& options = {});

}  // namespace ivmesh
