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
/// tree and the same OBBs FCL's own build gives (collision queries, which test only the OBBs,
/// traverse it identically), but each node's RSS is the one its OBB encloses (the OBB's two long
/// sides, swept by its half thickness), not FCL's tighter numerical fit, which took most of the
/// build time. The RSS bounds distance queries only, whose results it does not change.
/// Precondition: at least one triangle.
std::shared_ptr<fcl::BVHModel<fcl::OBBRSS<double>>> BuildObstacleBvh(
    const std::vector<TriangleMesh>& meshes);

}  // namespace tetherplan
