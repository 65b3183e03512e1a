// Denoising (preprocess/denoise.hpp) on the CPU path: exp_neg against std::exp, what each filter
// keeps (a constant, the mean, a sharp step) and removes (noise), the estimated default on a noisy
// sphere (the mesh's mean distance to the clean isosurface, by the checker, falls at least 2×) and
// on the CT head's upper half, bone at 300.5 (pieces at least halve, the largest, the skull, does not
// break up; skipped without the data).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "check/checker.hpp"
#include "core/error.hpp"
#include "core/volume.hpp"
#include "extract/mesher.hpp"
#include "io/volume_reader.hpp"
#include "preprocess/denoise.hpp"
#include "preprocess/filters.hpp"
#include "preprocess/ref/exp_neg.hpp"
#include "synth/analytic.hpp"

using namespace ivmesh;

namespace {

Volume with_noise(Volume v, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, sigma);
  for (float& x : v.data) x = float(x + n(rng));
  return v;
}

double rms_difference(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(s / double(a.size()));
}

// A 24×20×16 step: 0 for x < 12, 100 beyond.
Volume step_volume() {
  Volume v = make_volume(24, 20, 16);
  for (int64_t k = 0; k < 16; ++k)
    for (int64_t j = 0; j < 20; ++j)
      for (int64_t i = 0; i < 24; ++i) v.at(i, j, k) = i < 12 ? 0.0f : 100.0f;
  return v;
}

BackendChoice cpu() {
  BackendChoice c;
  c.requested = Backend::cpu;
  return c;
}

// The surface mesh of `v` at 0 and the checker's boundary distances to `truth`'s isosurface 0.
nlohmann::json surface_against(const Volume& v, const Volume& truth) {
  MeshParams p;
  p.region.mode = MeshMode::surface;
  p.element = ElementType::tri;
  p.region.iso1 = 0;
  MeshResult r = mesh_volume(v, p);
  CheckOptions co;
  co.volume = &truth, co.iso1 = 0.0;
  return check_mesh(r.mesh, co);
}

}  // namespace

TEST_CASE("denoise: exp_neg is e^-x within 4e-6, and 0 from 16 on", "[denoise]") {
  CHECK(ref::exp_neg(0.0f) == 1.0f);
  double worst = 0;
  for (int i = 0; i < 16000; ++i) {
    const float x = float(i) * 0.001f;
    worst = std::max(worst, std::fabs(double(ref::exp_neg(x)) * std::exp(double(x)) - 1));
  }
  INFO("worst relative error " << worst);
  CHECK(worst < 4e-6);
  CHECK(ref::exp_neg(16.0f) == 0.0f);
  CHECK(ref::exp_neg(1e30f) == 0.0f);
}

TEST_CASE("denoise: bilateral keeps a sharp step and removes most of its noise", "[denoise]") {
  const Volume clean = step_volume();
  const Volume noisy = with_noise(clean, 5, 7);
  BackendChoice c = cpu();
  const std::vector<float> out = run_bilateral(noisy, 1, 15, c);
  const double before = rms_difference(noisy.data, clean.data), after = rms_difference(out, clean.data);
  INFO("rms error " << before << " -> " << after);
  CHECK(after < 0.5 * before);  // a 100-unit step smeared by a blur would be far worse
  BackendChoice c2 = cpu();
  const Volume flat = [] {
    Volume v = make_volume(9, 8, 7);
    for (float& x : v.data) x = 42.5f;
    return v;
  }();
  for (float x : run_bilateral(flat, 1.5, 1, c2)) REQUIRE(x == Approx(42.5f).epsilon(1e-6));
}

TEST_CASE("denoise: Perona-Malik diffusion keeps the mean and the step, removes noise", "[denoise]") {
  const Volume clean = step_volume();
  const Volume noisy = with_noise(clean, 5, 11);
  BackendChoice c = cpu();
  const std::vector<float> out = run_diffusion(noisy, 10, 10, c);
  double m0 = 0, m1 = 0;
  for (size_t i = 0; i < out.size(); ++i) m0 += noisy.data[i], m1 += out[i];
  CHECK(m1 == Approx(m0).epsilon(1e-5));  // Neumann borders: no flux leaves the volume
  const double before = rms_difference(noisy.data, clean.data), after = rms_difference(out, clean.data);
  INFO("rms error " << before << " -> " << after);
  CHECK(after < 0.5 * before);
}

TEST_CASE("denoise: the default estimate finds the noise and the contrast", "[denoise]") {
  const Volume noisy = with_noise(step_volume(), 4, 3);
  const NoiseEstimate e = estimate_noise(noisy);
  INFO("sigma " << e.sigma << " p1 " << e.p1 << " p99 " << e.p99);
  CHECK(e.sigma == Approx(4).epsilon(0.15));  // the step's own residual is a thin minority
  CHECK(e.scale == Approx(std::max(3 * e.sigma, (e.p99 - e.p1) / 12)));
  const DenoiseParams p = default_denoise(e);
  REQUIRE(p.bilateral);
  REQUIRE(p.diffusion);
  CHECK(p.bilateral->sigma_s == 1);
  CHECK(p.diffusion->iterations == 10);
  CHECK(p.diffusion->k == Approx(2 * e.scale / 3));
}

TEST_CASE("denoise: impossible parameters and NaN samples are refused", "[denoise]") {
  for (auto b : {BilateralParams{0, 1}, BilateralParams{1, -1}, BilateralParams{NAN, 1}, BilateralParams{9, 1},
                 BilateralParams{1, 1e-30}}) {
    DenoiseParams p;
    p.bilateral = b;
    CHECK_THROWS_AS(validate_denoise(p), Error);
  }
  for (auto d :
       {DiffusionParams{0, 1}, DiffusionParams{3, 0}, DiffusionParams{3, INFINITY}, DiffusionParams{3, 1e-30}}) {
    DenoiseParams p;
    p.diffusion = d;
    CHECK_THROWS_AS(validate_denoise(p), Error);
  }
  Volume v = step_volume();
  v.data[5] = NAN;
  BackendChoice c = cpu();
  CHECK_THROWS_AS(denoise(v, DenoiseParams{}, c), Error);
}

TEST_CASE("denoise: the default halves a noisy sphere's distance to the clean isosurface", "[denoise]") {
  const AnalyticCase sphere = make_sphere(41, 13);
  const Volume noisy = with_noise(sphere.volume, 1, 2026);
  BackendChoice c = cpu();
  DenoiseReport rep;
  const Volume denoised = denoise(noisy, DenoiseParams{}, c, &rep);
  const nlohmann::json before = surface_against(noisy, sphere.volume), after = surface_against(denoised, sphere.volume);
  const double b = before["iso_distance_vox"]["mean"], a = after["iso_distance_vox"]["mean"];
  INFO(denoise_summary(rep) << "; mean distance " << b << " -> " << a << " voxels");
  std::printf("noisy sphere 41^3 r 13 sigma 1: mean boundary distance %.4f -> %.4f voxels; %s\n", b, a,
              denoise_summary(rep).c_str());
  CHECK(a * 2 <= b);
  CHECK(after["boundary"]["components"].size() == 1);
}

// The CT head's bone at 300.5: boundary pieces, and the genus of the largest (the skull).
struct BonePieces {
  size_t pieces = 0, faces = 0, largest_faces = 0;
  int largest_genus = -1;
};

static BonePieces bone_pieces(const Volume& v) {
  MeshParams p;
  p.region.mode = MeshMode::surface;
  p.element = ElementType::tri;
  p.region.iso1 = 300.5;
  const nlohmann::json check = check_mesh(mesh_volume(v, p).mesh);
  BonePieces b;
  b.pieces = check["boundary"]["components"].size();
  for (const auto& c : check["boundary"]["components"]) {
    b.faces += c["faces"].get<size_t>();
    if (c["faces"].get<size_t>() > b.largest_faces) b.largest_faces = c["faces"], b.largest_genus = c["genus"].is_null() ? -1 : c["genus"].get<int>();
  }
  return b;
}

TEST_CASE("denoise: the CT bone's pieces at least halve, the skull stays one piece", "[denoise][data]") {
  const std::string path = std::string(IVMESH_SHARED_DIR) + "/data/ct_head_promed0051.nrrd";
  if (!std::ifstream(path)) {
    WARN("no " << path << ": skipping the CT denoising test");
    return;
  }
  // The upper half, slices 54..107 of 108 (the vault and the orbits), to keep the test short.
  const Volume full = read_volume(path);
  Volume ct = make_volume(full.dims[0], full.dims[1], 54);
  ct.spacing = full.spacing;
  std::copy(full.data.begin() + std::ptrdiff_t(full.index(0, 0, 54)), full.data.end(), ct.data.begin());
  BackendChoice c = cpu();
  DenoiseReport rep;
  const Volume denoised = denoise(ct, DenoiseParams{}, c, &rep);
  const BonePieces before = bone_pieces(ct), after = bone_pieces(denoised);
  std::printf("CT bone 300.5, slices 54..107: %zu -> %zu pieces; the largest %zu of %zu -> %zu of %zu faces; %s\n",
              before.pieces, after.pieces, before.largest_faces, before.faces, after.largest_faces, after.faces,
              denoise_summary(rep).c_str());
  CHECK(after.pieces * 2 <= before.pieces);
  // The skull stays one piece: the largest does not break up, it gains what the noise cut off.
  CHECK(after.largest_faces >= before.largest_faces);
}
