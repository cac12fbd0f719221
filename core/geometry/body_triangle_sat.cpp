#include "core/geometry/body_triangle_sat.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace tetherplan {
namespace {

// Whether the closed intervals [lo1, hi1] and [lo2, hi2] are strictly apart. NaN bounds are
// never apart, so a query with non-finite input reads as intersecting.
bool Apart(double lo1, double hi1, double lo2, double hi2) { return hi1 < lo2 || lo1 > hi2; }

double Min3(double a, double b, double c) { return std::min(a, std::min(b, c)); }
double Max3(double a, double b, double c) { return std::max(a, std::max(b, c)); }

}  // namespace

BodyTriangleSat::BodyTriangleSat(const BodyBuilder& body) : directions_(body.params().directions) {
  // The normals of lines j and j + K/2 are opposite: K/2 lines carry every face normal (and,
  // turned by 90°, every edge direction) of the polygon.
  for (int j = 0; j < directions_ / 2; ++j) base_normals_[j] = body.SupportNormal(j, 0);
}

void BodyTriangleSat::SetBody(const Eigen::Vector3d* vertices_body, double theta_rad) {
  const int k_count = directions_, half = directions_ / 2;
  // Vertices 0..K−1 are the +y face (BodyBuilder::Vertices): profile vertex k and the
  // half-thickness, grown as the caller built them.
  for (int k = 0; k < k_count; ++k) {
    vertex_x_[k] = vertices_body[k].x();
    vertex_z_[k] = vertices_body[k].z();
  }
  half_thickness_ = vertices_body[0].y();
  const Eigen::Rotation2Dd turn(theta_rad);
  for (int j = 0; j < half; ++j) {
    const Eigen::Vector2d n = turn * base_normals_[j];
    normal_x_[j] = n.x();
    normal_z_[j] = n.y();
    // Profile vertex k is where support lines k and k + 1 meet, so line j holds vertices j − 1
    // and j (its support value) and the opposite line j + K/2 holds j + K/2 − 1 and j + K/2.
    // Both of each pair are taken, which keeps the extent that of the vertices' hull where
    // rounding leaves the polygon a hair from convex.
    auto along = [&](int k) {
      const int i = k < 0 ? k + k_count : k;  // only j − 1 at j = 0 wraps
      return n.x() * vertex_x_[i] + n.y() * vertex_z_[i];
    };
    line_hi_[j] = std::max(along(j - 1), along(j));
    line_lo_[j] = std::min(along(j + half - 1), along(j + half));
  }
}

void BodyTriangleSat::PolygonExtent(double dx, double dz, double* lo, double* hi) const {
  double low = dx * vertex_x_[0] + dz * vertex_z_[0], high = low;
  for (int k = 1; k < directions_; ++k) {
    const double x = dx * vertex_x_[k] + dz * vertex_z_[k];
    low = std::min(low, x);
    high = std::max(high, x);
  }
  *lo = low;
  *hi = high;
}

bool BodyTriangleSat::Intersects(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c) const {
  const int half = directions_ / 2;
  const double t = half_thickness_;
  // The cheap axes first, the ones that separate most misses: y, then the polygon normals.
  if (Apart(Min3(a.y(), b.y(), c.y()), Max3(a.y(), b.y(), c.y()), -t, t)) return false;
  // The triangle's vertices projected onto each normal line, kept for the edge axes below.
  std::array<double, kMaxDirections / 2> sa, sb, sc;
  for (int j = 0; j < half; ++j) {
    const double nx = normal_x_[j], nz = normal_z_[j];
    sa[j] = nx * a.x() + nz * a.z();
    sb[j] = nx * b.x() + nz * b.z();
    sc[j] = nx * c.x() + nz * c.z();
    if (Apart(Min3(sa[j], sb[j], sc[j]), Max3(sa[j], sb[j], sc[j]), line_lo_[j], line_hi_[j])) {
      return false;
    }
  }
  const Eigen::Vector3d edges[3] = {b - a, c - b, a - c};
  double lo, hi;
  // The triangle's normal: the body's extent is the polygon's along (N_x, N_z) widened by the
  // extrusion's t·|N_y|.
  const Eigen::Vector3d normal = edges[0].cross(edges[1]);
  PolygonExtent(normal.x(), normal.z(), &lo, &hi);
  const double reach = t * std::abs(normal.y());
  const double na = normal.dot(a), nb = normal.dot(b), nc = normal.dot(c);
  if (Apart(Min3(na, nb, nc), Max3(na, nb, nc), lo - reach, hi + reach)) return false;
  // Edge × y = (−E_z, 0, E_x): in the x–z plane, so the extrusion adds nothing.
  for (const Eigen::Vector3d& e : edges) {
    const double dx = -e.z(), dz = e.x();
    PolygonExtent(dx, dz, &lo, &hi);
    const double pa = dx * a.x() + dz * a.z(), pb = dx * b.x() + dz * b.z(),
                 pc = dx * c.x() + dz * c.z();
    if (Apart(Min3(pa, pb, pc), Max3(pa, pb, pc), lo, hi)) return false;
  }
  // Edge × the edge direction of line j, (−n_z, 0, n_x): the axis (E_y n_x, −E·n, E_y n_z),
  // along which a point (x, y, z) projects to E_y (n·(x, z)) − (E·n) y. Over the body that is
  // E_y [lo_j, hi_j] widened by t·|E·n|, with no scan.
  for (const Eigen::Vector3d& e : edges) {
    const double ey = e.y();
    for (int j = 0; j < half; ++j) {
      const double en = e.x() * normal_x_[j] + e.z() * normal_z_[j];
      const double pa = ey * sa[j] - en * a.y(), pb = ey * sb[j] - en * b.y(),
                   pc = ey * sc[j] - en * c.y();
      const double body_reach = t * std::abs(en);
      const double body_lo = std::min(ey * line_lo_[j], ey * line_hi_[j]) - body_reach;
      const double body_hi = std::max(ey * line_lo_[j], ey * line_hi_[j]) + body_reach;
      if (Apart(Min3(pa, pb, pc), Max3(pa, pb, pc), body_lo, body_hi)) return false;
    }
  }
  return true;
}

}  // namespace tetherplan
