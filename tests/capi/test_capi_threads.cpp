// Thread behaviour of the C ABI: tp_last_error() is per thread, and tp_body_mesh is reentrant
// (concurrent calls give bit-identical results to serial ones).

#include "tetherplan.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

// Spins until every participant arrived, so that the threads' calls overlap.
class StartLine {
 public:
  explicit StartLine(int count) : waiting_(count) {}
  void ArriveAndWait() {
    waiting_.fetch_sub(1);
    while (waiting_.load() > 0) std::this_thread::yield();
  }

 private:
  std::atomic<int> waiting_;
};

struct Failure {
  int status = 0;
  std::string message;
  int mismatches = 0;  // iterations where this thread saw another thread's message
};

TEST(CapiThreads, LastErrorIsThreadLocal) {
  const double p1[3] = {0, 0, 0};
  const double p2[3] = {0.5, 0, 0};
  constexpr int kIterations = 20000;

  // The main thread's own failure must survive the workers' failures.
  double out_state[6];
  ASSERT_EQ(tp_formation_compose(p1, p1, out_state), TP_ERR_INVALID_ARGUMENT);
  const std::string main_message = tp_last_error();
  ASSERT_NE(main_message.find("coincide"), std::string::npos);

  StartLine start(2);
  Failure too_few, null_pointer;
  std::string fresh_a, fresh_b;
  std::thread a([&] {
    fresh_a = tp_last_error();
    start.ArriveAndWait();
    double xyz[3];
    for (int i = 0; i < kIterations; ++i) {
      too_few.status = tp_rope_points(p1, p2, 1.0, 1, xyz, 1, nullptr);
      const char* message = tp_last_error();
      if (std::strstr(message, "n must be >= 2") == nullptr) ++too_few.mismatches;
      if (i == 0) too_few.message = message;
    }
  });
  std::thread b([&] {
    fresh_b = tp_last_error();
    start.ArriveAndWait();
    tp_catenary c;
    for (int i = 0; i < kIterations; ++i) {
      null_pointer.status = tp_catenary_solve(nullptr, p2, 1.0, &c);
      const char* message = tp_last_error();
      if (std::strstr(message, "p1 is NULL") == nullptr) ++null_pointer.mismatches;
      if (i == 0) null_pointer.message = message;
    }
  });
  a.join();
  b.join();

  EXPECT_EQ(fresh_a, "");  // a new thread has no error yet
  EXPECT_EQ(fresh_b, "");
  EXPECT_EQ(too_few.status, TP_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(too_few.mismatches, 0) << too_few.message;
  EXPECT_NE(too_few.message.find("tp_rope_points"), std::string::npos) << too_few.message;
  EXPECT_EQ(null_pointer.status, TP_ERR_NULL_POINTER);
  EXPECT_EQ(null_pointer.mismatches, 0) << null_pointer.message;
  EXPECT_NE(null_pointer.message.find("tp_catenary_solve"), std::string::npos)
      << null_pointer.message;
  EXPECT_EQ(tp_last_error(), main_message);
}

struct Mesh {
  std::vector<double> vertices;
  std::vector<int32_t> triangles;
  int status = -1000;
};

Mesh BodyMesh(const std::array<double, 6>& state, double rope_length, const tp_body_options& opts) {
  Mesh mesh;
  size_t vertex_count = 0, triangle_count = 0;
  const int query = tp_body_mesh(state.data(), rope_length, &opts, nullptr, 0, &vertex_count,
                                 nullptr, 0, &triangle_count);
  if (query != TP_ERR_BUFFER_TOO_SMALL) {
    mesh.status = query;
    return mesh;
  }
  mesh.vertices.resize(3 * vertex_count);
  mesh.triangles.resize(3 * triangle_count);
  mesh.status = tp_body_mesh(state.data(), rope_length, &opts, mesh.vertices.data(), vertex_count,
                             &vertex_count, mesh.triangles.data(), triangle_count, &triangle_count);
  return mesh;
}

bool Identical(const Mesh& a, const Mesh& b) {
  return a.status == b.status && a.vertices.size() == b.vertices.size() &&
         a.triangles == b.triangles &&
         std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(double)) == 0;
}

TEST(CapiThreads, ConcurrentBodyMeshesEqualSerialOnes) {
  constexpr double kRopeLength = 1.2;
  constexpr int kStates = 200;
  constexpr int kThreads = 4;
  constexpr int kRounds = 5;

  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> centre(-5, 5), yaw(-M_PI, M_PI), distance(0.05, 1.19),
      theta(-1.4, 1.4);
  std::vector<std::array<double, 6>> states(kStates);
  std::vector<tp_body_options> options(kStates);
  for (int i = 0; i < kStates; ++i) {
    states[i] = {centre(rng), centre(rng), centre(rng), yaw(rng), distance(rng), theta(rng)};
    ASSERT_EQ(tp_body_options_init(&options[i], TP_BODY_OPTIONS_VERSION), TP_OK);
    options[i].directions = 8 + 4 * ((i * 37) % 63);  // multiples of 4 in 8..256
    options[i].uav_radius = 0.02 + 0.001 * (i % 100);
  }
  states[0][4] = 1.5;  // a taut rope: the failure must be reproduced identically too

  std::vector<Mesh> serial(kStates);
  for (int i = 0; i < kStates; ++i) serial[i] = BodyMesh(states[i], kRopeLength, options[i]);
  EXPECT_EQ(serial[0].status, TP_ERR_TAUT_ROPE);
  for (int i = 1; i < kStates; ++i) ASSERT_EQ(serial[i].status, TP_OK) << "state " << i;

  StartLine start(kThreads);
  std::vector<int> mismatches(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      start.ArriveAndWait();
      for (int round = 0; round < kRounds; ++round) {
        for (int j = 0; j < kStates; ++j) {
          const int i = (t % 2 == 0) ? (j * (2 * t + 1) + round) % kStates
                                     : kStates - 1 - (j + round * 7) % kStates;
          if (!Identical(BodyMesh(states[i], kRopeLength, options[i]), serial[i])) {
            ++mismatches[t];
          }
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

}  // namespace
