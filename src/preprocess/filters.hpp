// The denoising filters as backend kernels (DESIGN §2–3): the bilateral filter and Perona–Malik
// diffusion (preprocess/ref/bilateral.hpp, diffusion.hpp say what they compute) on the Vulkan
// device (shaders/bilateral.comp, diffusion.comp) or their CPU twins, as the BackendChoice says
// (device/backend.hpp). Both backends give identical bytes. Large volumes run on the device in
// z-slabs whose planes, with the filter's halo, fit one storage-buffer window.
#pragma once
#include <cstdint>
#include <vector>

#include "core/volume.hpp"
#include "device/backend.hpp"

namespace ivmesh {

// sigma_s in voxels (radius 2σ_s), sigma_r in data units; both > 0 (internal Error otherwise:
// callers validate). Returns the filtered samples.
std::vector<float> run_bilateral(const Volume& v, double sigma_s, double sigma_r, BackendChoice& choice);
// `iterations` explicit steps with edge threshold k (data units).
std::vector<float> run_diffusion(const Volume& v, int iterations, double k, BackendChoice& choice);

}  // namespace ivmesh
