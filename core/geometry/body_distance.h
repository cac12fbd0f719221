#pragma once
// How far a point lies outside the V body of a formation state: the execution monitor's test of
// whether the flown rope stayed inside the body the plan was certified with.

#include "core/geometry/body.h"
#include "core/geometry/formation.h"

#include <Eigen/Core>

namespace tetherplan {

/// The Euclidean distance (m) from p_world to the V body of `state` built by `body` (0 inside or
/// on it): the body is the in-plane profile extruded by ±half_thickness_m across the formation
/// plane, so the distance is hypot(distance to the profile in the plane, excess across it).
/// NaN when the body cannot be built (non-finite state or point, taut rope). Never throws,
/// never allocates.
double DistanceOutsideBody(const BodyBuilder& body, const FormationState& state,
                           const Eigen::Vector3d& p_world);

/// The largest DistanceOutsideBody over `points` (0 when all lie inside; NaN as above), with
/// the profile built once.
double MaxDistanceOutsideBody(const BodyBuilder& body, const FormationState& state,
                              const Eigen::Vector3d* points_world, int count);

}  // namespace tetherplan
