#pragma once
// The obstacles' bounding volume hierarchy for FCL, built fast enough for multi-million-triangle
// meshes.

#include "core/geometry/triangle_mesh.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include <memory>
#include <vector>

namespace tetherplan {

/// One fcl::BVHModel<OBBRSS> of every triangle of `meshes` (world frame), in order: the same
/// tree and the same OBBs to the bit as FCL's own build (covariance axes, split at the mean
/// centroid), so collision queries, which test only the OBBs, traverse it identically. It is
/// faster for big meshes: the covariance, extents and split are computed inline (the split from
/// the fit's own sums), and each node's RSS is the one its OBB encloses (the OBB's two long
/// sides, swept by its half thickness) instead of FCL's tighter numerical fit, which took a
/// third of the build. The RSS bounds only distance queries, whose results it does not change.
/// Precondition: at least one triangle.
std::shared_ptr<fcl::BVHModel<fcl::OBBRSS<double>>> BuildObstacleBvh(
    const std::vector<TriangleMesh>& meshes);

}  // namespace tetherplan
