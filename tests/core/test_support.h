// Shared helpers for the C++ tests and benchmarks: synthetic geometry (axis-aligned box facets,
// binary and ASCII STL writers), a self-deleting temporary directory, formation-state shorthands
// and the location of the shipped scenarios. Header-only and free of gtest, so that benchmarks
// can include it too (as "tests/core/test_support.h").

#ifndef TETHERPLAN_TESTS_CORE_TEST_SUPPORT_H_
#define TETHERPLAN_TESTS_CORE_TEST_SUPPORT_H_

#include "core/geometry/formation.h"
#include "core/planning/formation_planner.h"

#include <Eigen/Core>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace tetherplan {
namespace testing {

/// `text` with the first `from` replaced by `to`; throws (failing the test) when `from` is
/// missing, so that an edit meant to break a file cannot silently leave it valid.
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("Replace: '" + from + "' is not in the text");
  return text.replace(at, from.size(), to);
}

inline constexpr double kDeg = M_PI / 180;

// Planning in tests ends on its own or on a budget of collision checks, never on the clock, so
// that a slow build (sanitizers, a loaded machine) gets the same outcomes: the time limits are
// never reached, and a search that cannot succeed ends after kCheckBudget queries (the most any
// succeeding search in the tests made, re-checks included, was 84,065: prm, seed 43, window).
inline constexpr double kNeverReachedS = 3600;
inline constexpr long kCheckBudget = 200000;

/// `request` with the clock taken out of its outcome (see kCheckBudget).
inline PlanRequest ClockFree(PlanRequest request) {
  request.time_limit_s = kNeverReachedS;
  request.simplify_time_s = kNeverReachedS;
  request.max_checks = kCheckBudget;
  return request;
}

// ---------------------------------------------------------------------------------------------
// Synthetic geometry.

using Facet = std::array<Eigen::Vector3d, 3>;

// The 12 outward, counter-clockwise triangles of an axis-aligned box (inward if `flip`).
inline void AddBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool flip,
                   std::vector<Facet>* facets) {
  auto corner = [&](int i) {
    return Eigen::Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                           i & 4 ? hi.z() : lo.z());
  };
  // Faces as corner quads, counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    Facet a{corner(q[0]), corner(q[1]), corner(q[2])};
    Facet b{corner(q[0]), corner(q[2]), corner(q[3])};
    if (flip) {
      std::swap(a[1], a[2]);
      std::swap(b[1], b[2]);
    }
    facets->push_back(a);
    facets->push_back(b);
  }
}

// The 12 outward triangles of an axis-aligned box.
inline void AddBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   std::vector<Facet>* facets) {
  AddBox(lo, hi, /*flip=*/false, facets);
}

// A binary STL file of `facets` (normals from the winding); `header` fills the 80-byte header.
inline void WriteBinaryStl(const std::filesystem::path& path, const std::vector<Facet>& facets,
                           const char* header = "tetherplan test") {
  std::ofstream out(path, std::ios::binary);
  char header_bytes[80] = {};
  std::strncpy(header_bytes, header, sizeof header_bytes - 1);
  out.write(header_bytes, 80);
  const std::uint32_t count = static_cast<std::uint32_t>(facets.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const Facet& f : facets) {
    const Eigen::Vector3d n = (f[1] - f[0]).cross(f[2] - f[0]).normalized();
    float values[12];
    for (int i = 0; i < 3; ++i) values[i] = static_cast<float>(n[i]);
    for (int v = 0; v < 3; ++v)
      for (int i = 0; i < 3; ++i) values[3 + 3 * v + i] = static_cast<float>(f[v][i]);
    out.write(reinterpret_cast<const char*>(values), sizeof values);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

// An axis-aligned box as an ASCII STL file (outward triangles).
inline void WriteBoxStl(const std::string& path, const Eigen::Vector3d& lo,
                        const Eigen::Vector3d& hi) {
  std::vector<Facet> facets;
  AddBox(lo, hi, &facets);
  std::ofstream out(path);
  out << "solid box\n";
  for (const Facet& f : facets) {
    const Eigen::Vector3d n = (f[1] - f[0]).cross(f[2] - f[0]).normalized();
    out << "facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n outer loop\n";
    for (const Eigen::Vector3d& v : f) {
      out << "  vertex " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    }
    out << " endloop\nendfacet\n";
  }
  out << "endsolid box\n";
}

// ---------------------------------------------------------------------------------------------
// Files.

// A fresh directory under the system temporary directory, removed with everything in it on
// destruction. Its name is `prefix` + process id + "_" + a random number.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "tetherplan_test_") {
    std::random_device device;
    path_ = std::filesystem::temp_directory_path() /
            (prefix + std::to_string(::getpid()) + "_" + std::to_string(device()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The shipped scenarios: scenarios/ of the repository (override: TETHERPLAN_SCENARIO_DIR).
inline std::string ScenarioDir() {
  if (const char* dir = std::getenv("TETHERPLAN_SCENARIO_DIR")) return dir;
  const std::string file = __FILE__;
  return file.substr(0, file.rfind("/tests/core/")) + "/scenarios";
}

inline std::string ScenarioFile(const std::string& name) {
  return ScenarioDir() + "/" + name + "/scenario.yaml";
}

inline const std::vector<std::string>& ShippedScenarios() {
  static const std::vector<std::string> names = {"tunnel", "inclined_hole", "yaw_slot", "sag_gap",
                                                 "corridor_turn"};
  return names;
}

// ---------------------------------------------------------------------------------------------
// Formation states.

// A formation state with yaw and theta in degrees.
inline FormationState State(double x, double y, double z, double yaw_deg, double d,
                            double theta_deg) {
  FormationState s;
  s << x, y, z, yaw_deg * kDeg, d, theta_deg * kDeg;
  return s;
}

// A formation state with yaw and theta in radians.
inline FormationState StateRad(double x, double y, double z, double yaw_rad, double d,
                               double theta_rad) {
  FormationState s;
  s << x, y, z, yaw_rad, d, theta_rad;
  return s;
}

}  // namespace testing
}  // namespace tetherplan

#endif  // TETHERPLAN_TESTS_CORE_TEST_SUPPORT_H_
