// The end of the meshing pipeline (DESIGN §1 data flow: ... → transform → check → write), shared
// by `ivmesh mesh` and the Python module: what follows mesh_volume (extract/mesher.hpp) for one
// mesh, and the report that `mesh --report` writes (DESIGN §5).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "core/progress.hpp"
#include "core/volume.hpp"
#include "extract/mesher.hpp"
#include "io/mesh_writer.hpp"
#include "preprocess/denoise.hpp"
#include "preprocess/spectrum.hpp"

namespace ivmesh {

struct FinishOptions {
  bool check = true;        // run the independent checker (the report's `check`)
  std::string output;       // write the mesh here (write_mesh, atomically); empty: no write
  MeshWriteOptions write;
  std::string input;        // the report's input.file
  double read_ms = 0;       // the report's timings_ms.read
  nlohmann::json denoise;   // the report's parameters.denoise (preprocess/denoise.hpp), null: none
  ProgressFn progress;      // hears the transform, check and write stages (core/progress.hpp)
};

// The stages before mesh_volume that `mesh --denoise` and `--iso auto` add, shared with Python.
// The denoised volume, on the backend the mesh asks for (params.backend, params.device).
Volume denoise_for_mesh(const Volume& volume, const DenoiseParams& denoising, const MeshParams& params,
                        DenoiseReport* report);
// The contour spectrum whose suggested[0] is the isovalue; an input Error when it suggests none.
Spectrum auto_isovalue_spectrum(const Volume& volume);

// Maps r.mesh to physical space, checks it, writes it and returns the report: ivmesh_version,
// timings_ms (read, the mesher's stages, transform, check, write), input, memory, parameters,
// counts, counters (integers where whole), backend, quality_before/after and check. A mesh that
// fails the checker is still written; report["check"]["valid"] says so.
nlohmann::json finish_mesh(const Volume& volume, const MeshParams& params, MeshResult& r, const FinishOptions& options);

// The report's `parameters` (the options with their units; `output` is the file written).
nlohmann::json mesh_parameters_json(const MeshParams& params, const std::string& output);

}  // namespace ivmesh
