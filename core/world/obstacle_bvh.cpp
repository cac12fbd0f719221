#include "core/world/obstacle_bvh.h"

#include <fcl/geometry/bvh/detail/BV_fitter.h>
#include <fcl/geometry/bvh/detail/BV_splitter.h>
#include <fcl/math/geometry.h>

#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>

namespace tetherplan {
namespace {

using Bv = fcl::OBBRSS<double>;

// The sum of the corners of the triangles the fitter fitted last: FCL's splitter (split at the
// mean of the centroids) sums exactly these, in the same order, right after the fit.
struct LastFit {
  const unsigned int* primitives = nullptr;
  int count = 0;
  Eigen::Vector3d corner_sum = Eigen::Vector3d::Zero();
};

// FCL's OBBRSS fitter without its RSS fit, and with its covariance and extents computed inline
// (FCL calls a non-inline Triangle::operator[] per corner): the same operations in the same
// order, so the same OBBs to the bit (tests/core/world/test_obstacle_bvh.cpp compares them).
class ObbRssFitter : public fcl::detail::BVFitterBase<Bv> {
 public:
  // `triangles`: every triangle's vertex indices, as the model holds them.
  ObbRssFitter(std::vector<Eigen::Vector3i> triangles, std::shared_ptr<LastFit> last)
      : triangles_(std::move(triangles)), last_(std::move(last)) {}

  void set(fcl::Vector3<double>* vertices, fcl::Triangle* /*triangles*/,
           fcl::BVHModelType /*type*/) override {
    vertices_ = vertices;
  }
  // Obstacles never move: there are no previous vertices to enclose.
  void set(fcl::Vector3<double>* vertices, fcl::Vector3<double>* /*previous*/,
           fcl::Triangle* triangles, fcl::BVHModelType type) override {
    set(vertices, triangles, type);
  }

  Bv fit(unsigned int* primitives, int count) override {
    Bv bv;
    fcl::Matrix3<double> eigenvectors;
    fcl::Vector3<double> eigenvalues;
    fcl::eigen_old(Covariance(primitives, count), eigenvalues, eigenvectors);
    fcl::axisFromEigen(eigenvectors, eigenvalues, bv.obb.axis);
    ExtentAndCenter(primitives, count, bv.obb.axis, &bv.obb.To, &bv.obb.extent);
    // The rectangle through the box's middle across its third axis (the smallest spread),
    // from corner To along the first two, swept by the half thickness: it holds the box.
    const Eigen::Vector3d& e = bv.obb.extent;
    bv.rss.axis = bv.obb.axis;
    bv.rss.To = bv.obb.To - bv.obb.axis.col(0) * e[0] - bv.obb.axis.col(1) * e[1];
    bv.rss.l[0] = 2 * e[0];
    bv.rss.l[1] = 2 * e[1];
    bv.rss.r = e[2];
    return bv;
  }

  void clear() override { vertices_ = nullptr; }

 private:
  // fcl::getCovariance of the triangles' corners.
  fcl::Matrix3<double> Covariance(const unsigned int* primitives, int count) const {
    Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
    double s00 = 0, s11 = 0, s22 = 0, s01 = 0, s02 = 0, s12 = 0;
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3i& t = triangles_[primitives[i]];
      const Eigen::Vector3d &p1 = vertices_[t[0]], &p2 = vertices_[t[1]], &p3 = vertices_[t[2]];
      s1 += (p1 + p2 + p3).eval();
      s00 += (p1[0] * p1[0] + p2[0] * p2[0] + p3[0] * p3[0]);
      s11 += (p1[1] * p1[1] + p2[1] * p2[1] + p3[1] * p3[1]);
      s22 += (p1[2] * p1[2] + p2[2] * p2[2] + p3[2] * p3[2]);
      s01 += (p1[0] * p1[1] + p2[0] * p2[1] + p3[0] * p3[1]);
      s02 += (p1[0] * p1[2] + p2[0] * p2[2] + p3[0] * p3[2]);
      s12 += (p1[1] * p1[2] + p2[1] * p2[2] + p3[1] * p3[2]);
    }
    *last_ = {primitives, count, s1};
    const int points = 3 * count;
    fcl::Matrix3<double> m;
    m(0, 0) = s00 - s1[0] * s1[0] / points;
    m(1, 1) = s11 - s1[1] * s1[1] / points;
    m(2, 2) = s22 - s1[2] * s1[2] / points;
    m(0, 1) = s01 - s1[0] * s1[1] / points;
    m(1, 2) = s12 - s1[1] * s1[2] / points;
    m(0, 2) = s02 - s1[0] * s1[2] / points;
    m(1, 0) = m(0, 1);
    m(2, 0) = m(0, 2);
    m(2, 1) = m(1, 2);
    return m;
  }

  // fcl::getExtentAndCenter of the triangles' corners along `axis`.
  void ExtentAndCenter(const unsigned int* primitives, int count, const fcl::Matrix3<double>& axis,
                       fcl::Vector3<double>* center, fcl::Vector3<double>* extent) const {
    const double real_max = std::numeric_limits<double>::max();
    Eigen::Vector3d min_coord = Eigen::Vector3d::Constant(real_max);
    Eigen::Vector3d max_coord = Eigen::Vector3d::Constant(-real_max);
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3i& t = triangles_[primitives[i]];
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d& p = vertices_[t[j]];
        const Eigen::Vector3d proj(axis.col(0).dot(p), axis.col(1).dot(p), axis.col(2).dot(p));
        for (int k = 0; k < 3; ++k) {
          if (proj[k] > max_coord[k]) max_coord[k] = proj[k];
          if (proj[k] < min_coord[k]) min_coord[k] = proj[k];
        }
      }
    }
    const Eigen::Vector3d o = (max_coord + min_coord) / 2;
    center->noalias() = axis * o;
    extent->noalias() = (max_coord - min_coord) / 2;
  }

  std::vector<Eigen::Vector3i> triangles_;
  std::shared_ptr<LastFit> last_;
  const fcl::Vector3<double>* vertices_ = nullptr;
};

// FCL's OBBRSS splitter (SPLIT_METHOD_MEAN: along the OBB's first axis, at the mean of the
// triangles' centroids), taking the centroid sum from the fit of the same node instead of
// summing again.
class MeanSplitter : public fcl::detail::BVSplitterBase<Bv> {
 public:
  explicit MeanSplitter(std::shared_ptr<const LastFit> last) : last_(std::move(last)) {}

  void set(fcl::Vector3<double>* /*vertices*/, fcl::Triangle* /*triangles*/,
           fcl::BVHModelType /*type*/) override {}

  void computeRule(const Bv& bv, unsigned int* primitives, int count) override {
    if (last_->primitives != primitives || last_->count != count) {
      throw std::logic_error("BuildObstacleBvh: a split without the fit of its node");
    }
    split_vector_ = bv.obb.axis.col(0);
    const Eigen::Vector3d& c = last_->corner_sum;
    split_value_ =
        (c[0] * split_vector_[0] + c[1] * split_vector_[1] + c[2] * split_vector_[2]) / (3 * count);
  }

  bool apply(const fcl::Vector3<double>& q) const override {
    return split_vector_.dot(q) > split_value_;
  }

  void clear() override {}

 private:
  std::shared_ptr<const LastFit> last_;
  Eigen::Vector3d split_vector_ = Eigen::Vector3d::UnitX();
  double split_value_ = 0;
};

}  // namespace

std::shared_ptr<fcl::BVHModel<Bv>> BuildObstacleBvh(const std::vector<TriangleMesh>& meshes) {
  std::size_t vertex_count = 0, triangle_count = 0;
  for (const TriangleMesh& mesh : meshes) {
    vertex_count += mesh.vertices.size();
    triangle_count += mesh.triangles.size();
  }
  std::vector<Eigen::Vector3i> all_triangles;
  all_triangles.reserve(triangle_count);
  auto model = std::make_shared<fcl::BVHModel<Bv>>();
  model->beginModel(static_cast<int>(triangle_count), static_cast<int>(vertex_count));
  std::vector<fcl::Triangle> triangles;
  int base = 0;
  for (const TriangleMesh& mesh : meshes) {
    triangles.clear();
    triangles.reserve(mesh.triangles.size());
    for (const Eigen::Vector3i& t : mesh.triangles) {
      triangles.emplace_back(t[0], t[1], t[2]);
      all_triangles.push_back(t.array() + base);
    }
    model->addSubModel(mesh.vertices, triangles);  // offsets the indices by the vertices so far
    base += static_cast<int>(mesh.vertices.size());
  }
  auto last = std::make_shared<LastFit>();
  model->bv_fitter = std::make_shared<ObbRssFitter>(std::move(all_triangles), last);
  model->bv_splitter = std::make_shared<MeanSplitter>(last);
  model->endModel();
  // FCL keeps them for refits, which never happen: drop the triangle copy.
  model->bv_fitter = std::make_shared<fcl::detail::BVFitter<Bv>>();
  model->bv_splitter =
      std::make_shared<fcl::detail::BVSplitter<Bv>>(fcl::detail::SPLIT_METHOD_MEAN);
  return model;
}

}  // namespace tetherplan
