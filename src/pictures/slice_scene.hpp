// What a slice picture shows (`ivmesh slice`, `mesh --preview`): the grey image plane, when there
// is a volume, under the mesh's cut through that plane (pictures/plane_cut.hpp), coloured by region
// or by element quality (pictures/palette.hpp), with a legend on the right. The PNG
// (pictures/slice_raster.cpp) and SVG (pictures/slice_svg.cpp) writers draw the same layout.
//
// With a volume the plane is its voxel plane `at` (rounded to the nearest) along the axis, and the
// view is that whole plane; without one, `at` is a physical coordinate and the view is the mesh's
// bounding box (plus 3 %) on white. In-plane axis u runs to the right and v up; voxels are drawn
// as rectangles in the proportions of their spacing along u and v.
#pragma once
#include <string>
#include <vector>

#include "core/mesh.hpp"
#include "core/volume.hpp"
#include "pictures/palette.hpp"
#include "pictures/plane_cut.hpp"
#include "pictures/slice_image.hpp"

namespace ivmesh {

enum class SliceColour { region, quality };

struct SliceScene {
  PlaneCut cut;
  GreySlice grey;  // empty without a volume
  double u_lo = 0, u_hi = 1, v_lo = 0, v_hi = 1;  // the view, in the cut's coordinates
  SliceColour colour = SliceColour::region;
  // Pixel aspect of a voxel along u and v: the spacings over the smaller of the two (1, 1 without
  // a volume), so an anisotropic plane keeps its physical proportions.
  double aspect_u = 1, aspect_v = 1;
  std::vector<int32_t> regions;  // the regions in the cut, sorted (the legend)
  bool has_tets = false, has_hexes = false;
};

// The default plane: the volume's middle voxel plane along `axis`, or without a volume the middle
// of the mesh's coordinate range.
double centre_plane(const Mesh& mesh, const Volume* volume, int axis);
// The axis named "x", "y" or "z" (0, 1, 2); -1 otherwise.
int axis_from_name(const std::string& name);

// The plane actually cut: `at` rounded to a voxel plane with a volume, else `at`. Throws a usage
// Error when it is outside the volume (or, without one, misses the mesh).
double slice_plane(const Mesh& mesh, const Volume* volume, int axis, double at);

// Throws a usage Error when the plane is outside the volume (or, without one, misses the mesh).
SliceScene make_slice_scene(const Mesh& mesh, const Volume* volume, int axis, double at, SliceColour colour);

// Where things go in the picture: scale_u and scale_v pixels per unit of u and v (with a volume, a
// whole number times the voxel's aspect, so voxels of an isotropic plane are equal square blocks),
// at least ~800 pixels along the view's long side, and a legend column.
struct SliceLayout {
  double scale_u = 1, scale_v = 1;
  int view_w = 0, view_h = 0, legend_w = 150, width = 0, height = 0;
  double u_lo = 0, v_hi = 0;
  double x(double u) const { return (u - u_lo) * scale_u; }
  double y(double v) const { return (v_hi - v) * scale_v; }
};
SliceLayout slice_layout(const SliceScene& scene);

// The colour of one cut polygon.
Rgb polygon_colour(const SliceScene& scene, const CutPolygon& p);
// Element edges are drawn only when the cut polygons are big enough to see (mean ≥ 16 pixels).
bool draw_element_edges(const SliceScene& scene, const SliceLayout& layout);

// The polygons' opacity: 1 on white, else 0.55 for regions (the image shows through) and 0.85 for
// quality (the colour is the value, so it must stay readable).
double fill_alpha(const SliceScene& scene);

// Writes the picture as .png or .svg (by extension) through AtomicFile; usage Error otherwise.
void write_slice_picture(const std::string& path, const SliceScene& scene);
// True when `path` ends in .png or .svg.
bool is_slice_picture_extension(const std::string& path);

}  // namespace ivmesh
