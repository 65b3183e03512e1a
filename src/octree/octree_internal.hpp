// The device path of run_octree (octree_device.cpp), called from octree_cpu.cpp's backend choice.
#pragma once
#include "octree/backend_internal.hpp"
#include "octree/octree.hpp"

namespace ivmesh::detail {

// Fills r (cells already set); throws Error{device} for any device failure or limit.
void octree_device(host::Context& ctx, const Volume& v, const OctreeRequest& req, BackendChoice& choice,
                   OctreeResult& r);

}  // namespace ivmesh::detail
