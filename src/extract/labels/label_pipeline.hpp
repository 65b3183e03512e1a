// `mesh --mode labels` as a pipeline stage (issue 19): the labelled image → label volume
// (selection, minimum size) → labels mesher → quality improvement (roles from the label pairs,
// quality/label_roles.hpp; --no-improve: the raw mesh) → quality summaries, as a MeshResult.
// --element tri keeps the interfaces alone: one non-manifold triangle surface with label pairs.
#pragma once
#include "core/progress.hpp"
#include "extract/mesher.hpp"

namespace ivmesh {

MeshResult mesh_label_volume(const Volume& volume, const MeshParams& params, const ProgressFn& progress = {});

}  // namespace ivmesh
