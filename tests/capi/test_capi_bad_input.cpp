// Hostile input over every exported C function (issue #9): NULL for each pointer, NaN, ±inf,
// huge, zero and negative values, out-of-range integers, capacity 0 and 1, wrong option
// versions. Every call must return a documented status other than TP_ERR_INTERNAL (reserved for
// bugs) with a non-empty tp_last_error() naming the function, write no output on failure
// (size answers excepted: a short buffer reports its required size) and set every handle output
// to NULL on failure. CoversEveryExport fails when an exported function has no case here.

#include "tetherplan.h"

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <array>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Never valid where a value is bounded (every double of the ABI is).
const std::vector<double> kNonFinite = {kNaN, kInf, -kInf};
const std::vector<double> kHuge = {1e300, -1e300};
// May be valid or not, depending on the parameter.
const std::vector<double> kEdge = {0.0, -0.0, -1.0, 1e-300, -1e-300, 1e300, -1e300};
const std::vector<int> kInts = {INT_MIN, -1, 0, 1, 2, 3, 7, 8, 99, INT_MAX};

std::vector<double> Join(std::vector<double> a, const std::vector<double>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string Repo() {
  const std::string file = __FILE__;
  return file.substr(0, file.rfind("tests/capi/"));
}

std::string Fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

enum class Want {
  kOk,
  kNull,       // TP_ERR_NULL_POINTER
  kInvalid,    // TP_ERR_INVALID_ARGUMENT
  kVersion,    // TP_ERR_VERSION
  kTooSmall,   // TP_ERR_BUFFER_TOO_SMALL
  kIo,         // TP_ERR_IO
  kCancelled,  // TP_ERR_CANCELLED
  kError,      // any documented error but TP_ERR_INTERNAL
  kMaybe,      // TP_OK or any documented error but TP_ERR_INTERNAL
};

bool Matches(Want want, int status) {
  switch (want) {
    case Want::kOk:
      return status == TP_OK;
    case Want::kNull:
      return status == TP_ERR_NULL_POINTER;
    case Want::kInvalid:
      return status == TP_ERR_INVALID_ARGUMENT;
    case Want::kVersion:
      return status == TP_ERR_VERSION;
    case Want::kTooSmall:
      return status == TP_ERR_BUFFER_TOO_SMALL;
    case Want::kIo:
      return status == TP_ERR_IO;
    case Want::kCancelled:
      return status == TP_ERR_CANCELLED;
    case Want::kError:
      return status < 0;
    case Want::kMaybe:
      return true;
  }
  return false;
}

bool Documented(int status) {
  return status == TP_OK || (status <= TP_ERR_NULL_POINTER && status >= TP_ERR_CANCELLED);
}

// The outputs of one call: an arena of sentinel bytes (any write on failure shows), size answers
// (exempt) and handle slots (NULL on failure, freed on success).
class Outs {
 public:
  static constexpr std::size_t kBytes = 1 << 17;

  Outs() : arena_(kBytes, 0xA5), snapshot_(arena_) {}

  /// The arena at byte `offset` as a T (callers keep their regions apart).
  template <typename T>
  T* As(std::size_t offset = 0) {
    return reinterpret_cast<T*>(arena_.data() + offset);
  }
  double* Doubles(std::size_t region = 0) { return As<double>(region * (kBytes / 4)); }
  int32_t* Ints() { return As<int32_t>(2 * (kBytes / 4)); }
  char* Text() { return As<char>(3 * (kBytes / 4)); }
  size_t* Size(int i) { return &sizes_[i]; }

  /// A handle output slot holding a dummy value that must become NULL on failure.
  template <typename T>
  T** Handle(int slot, void (*free_handle)(T*)) {
    slots_[slot].used = true;
    slots_[slot].value = Dummy();
    slots_[slot].free = [free_handle](void* h) { free_handle(static_cast<T*>(h)); };
    return reinterpret_cast<T**>(&slots_[slot].value);
  }

  /// Call after writing inputs into the arena (in/out structs): later writes count.
  void Ready() { snapshot_ = arena_; }

  bool Untouched() const { return arena_ == snapshot_; }

  /// Each used slot: NULL after a failure; freed after a success.
  std::string CheckHandles(bool ok) {
    std::string problems;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      Slot& s = slots_[i];
      if (!s.used) continue;
      if (ok) {
        if (s.value == Dummy()) problems += " handle " + std::to_string(i) + " unset on success;";
        if (s.value != nullptr && s.value != Dummy()) s.free(s.value);
      } else if (s.value != nullptr) {
        problems += " handle " + std::to_string(i) + " not NULL on failure;";
        if (s.value != Dummy()) s.free(s.value);
      }
      s.value = nullptr;
    }
    return problems;
  }

 private:
  struct Slot {
    bool used = false;
    void* value = nullptr;
    std::function<void(void*)> free;
  };
  static void* Dummy() { return reinterpret_cast<void*>(static_cast<std::uintptr_t>(0x10)); }

  std::vector<unsigned char> arena_, snapshot_;
  std::array<size_t, 4> sizes_{};
  std::array<Slot, 2> slots_;
};

// The calls made and the functions they covered.
int g_calls = 0;
std::set<std::string> g_covered;

// Runs `call` once with fresh outputs and checks the contract for `want`.
void Run(const std::string& fn, const std::string& label, Want want,
         const std::function<int(Outs&)>& call) {
  // A known message first, so that a failure that sets none shows.
  double state[6];
  const double p[3] = {0, 0, 0};
  if (fn == "tp_formation_compose") {
    tp_catenary_solve(p, p, 1.0, nullptr);
  } else {
    tp_formation_compose(p, p, state);
  }
  const std::string primed = tp_last_error();
  Outs o;
  const int status = call(o);
  ++g_calls;
  g_covered.insert(fn);
  const std::string message = tp_last_error();
  const std::string where = fn + "(" + label + "): status " + std::to_string(status) + " (" +
                            tp_status_string(status) + "), \"" + message + "\"";
  EXPECT_TRUE(Documented(status)) << where;
  EXPECT_NE(status, TP_ERR_INTERNAL) << where;
  EXPECT_TRUE(Matches(want, status)) << where;
  if (status != TP_OK) {
    EXPECT_NE(message, "") << where;
    EXPECT_NE(message, primed) << where;
    EXPECT_NE(message.find(fn), std::string::npos) << where;
    EXPECT_TRUE(o.Untouched()) << where << ": an output was written on failure";
  }
  const std::string handles = o.CheckHandles(status == TP_OK);
  EXPECT_EQ(handles, "") << where;
}

// Run for every value of `values`, labelled "name=value".
void Sweep(const std::string& fn, const std::string& name, const std::vector<double>& values,
           Want want, const std::function<int(Outs&, double)>& call) {
  for (double x : values) {
    Run(fn, name + "=" + Fmt(x), want, [&](Outs& o) { return call(o, x); });
  }
}

void SweepInts(const std::string& fn, const std::string& name, const std::vector<int>& values,
               Want want, const std::function<int(Outs&, int)>& call) {
  for (int x : values) {
    Run(fn, name + "=" + std::to_string(x), want, [&](Outs& o) { return call(o, x); });
  }
}

// Run with each element of the array `base` (n values) replaced by each of `values`.
void SweepArray(const std::string& fn, const std::string& name, const std::vector<double>& base,
                const std::vector<double>& values, Want want,
                const std::function<int(Outs&, const double*)>& call) {
  for (std::size_t i = 0; i < base.size(); ++i) {
    for (double x : values) {
      std::vector<double> a = base;
      a[i] = x;
      Run(fn, name + "[" + std::to_string(i) + "]=" + Fmt(x), want,
          [&](Outs& o) { return call(o, a.data()); });
    }
  }
}

// Functions that return a string for any int: never NULL or empty.
void StringOfInt(const std::string& fn, const char* (*f)(int)) {
  for (int x : kInts) {
    const char* s = f(x);
    ++g_calls;
    EXPECT_TRUE(s != nullptr && s[0] != '\0') << fn << "(" << x << ")";
  }
  g_covered.insert(fn);
}

// ---- the valid handles of the tunnel scenario -----------------------------------------------

struct Fixture {
  tp_scene* scene = nullptr;
  tp_path* solved = nullptr;
  tp_path* unsolved = nullptr;
  tp_trajectory* leader = nullptr;
  tp_trajectory* follower = nullptr;
  tp_sync* sync = nullptr;
  tp_mpc* mpc = nullptr;
  tp_flight* flight = nullptr;          // valid: planned in the grown scene
  tp_flight* invalid_flight = nullptr;  // the nominal scene's path fails the grown-scene check
  std::string scenario_file;

  ~Fixture() {
    tp_flight_free(invalid_flight);
    tp_flight_free(flight);
    tp_mpc_free(mpc);
    tp_sync_free(sync);
    tp_trajectory_free(follower);
    tp_trajectory_free(leader);
    tp_path_free(unsolved);
    tp_path_free(solved);
    tp_scene_free(scene);
  }
};

constexpr int kHorizon = 5;
const std::vector<double> kWaypoints1 = {0, 0, 1, 1, 0, 1, 2, 0.5, 1};
const std::vector<double> kWaypoints2 = {0, 0.7, 1, 1, 0.7, 1, 2, 1.2, 1};
const std::vector<double> kDurations = {1.0, 1.0};
const double kP1[3] = {0, 0, 1};
const double kP2[3] = {0.5, 0, 1};
constexpr double kRope = 1.2;
const std::vector<double> kState = {0, 0, 1, 0, 0.7, 0};

tp_fly_options QuickFly() {
  tp_fly_options f;
  tp_fly_options_init(&f, TP_FLY_OPTIONS_VERSION);
  f.hover_after = 0;
  f.monitor_clearance = 0;
  return f;
}

std::unique_ptr<Fixture> MakeFixture() {
  auto f = std::make_unique<Fixture>();
  f->scenario_file = Repo() + "scenarios/tunnel/scenario.yaml";
  if (tp_scene_load(&f->scene, f->scenario_file.c_str()) != TP_OK) return nullptr;
  tp_plan_options plan;
  tp_scene_plan_options(f->scene, (plan.version = TP_PLAN_OPTIONS_VERSION, &plan));
  int outcome = -1;
  if (tp_plan(f->scene, &plan, &f->solved) != TP_OK) return nullptr;
  tp_path_outcome(f->solved, &outcome, nullptr);
  if (outcome != TP_PLAN_SOLVED) return nullptr;
  if (tp_plan_with_budget(f->scene, &plan, 1, &f->unsolved) != TP_OK) return nullptr;
  if (tp_trajectory_pair_create(&f->leader, &f->follower, kWaypoints1.data(), kWaypoints2.data(), 3,
                                1.0, 2.0) != TP_OK)
    return nullptr;
  if (tp_sync_create(&f->sync, f->leader, f->follower, 1e-9) != TP_OK) return nullptr;
  tp_mpc_options m;
  tp_mpc_options_init(&m, TP_MPC_OPTIONS_VERSION);
  m.horizon_steps = kHorizon;
  if (tp_mpc_create(&f->mpc, &m) != TP_OK) return nullptr;
  const tp_fly_options fly = QuickFly();
  if (tp_fly(f->scene, f->solved, &fly, &f->invalid_flight) != TP_OK) return nullptr;
  tp_flight_summary summary;
  if (tp_flight_summary_get(f->invalid_flight, &summary) != TP_OK || summary.valid) return nullptr;
  tp_path* planned = nullptr;
  const int flown = tp_fly_plan(f->scene, &plan, &fly, &planned, &f->flight);
  tp_path_free(planned);
  if (flown != TP_OK || f->flight == nullptr) return nullptr;
  if (tp_flight_summary_get(f->flight, &summary) != TP_OK || !summary.valid) return nullptr;
  return f;
}

Fixture* fixture_ = nullptr;  // the valid handles, made once by the test

// ---- cases, one group of functions per test ------------------------------------------------

void VersionAndStrings() {
  ++g_calls;
  EXPECT_STRNE(tp_version(), "");
  g_covered.insert("tp_version");
  ++g_calls;
  EXPECT_EQ(tp_version_number(), TP_VERSION_NUMBER);
  g_covered.insert("tp_version_number");
  ++g_calls;
  EXPECT_NE(tp_last_error(), nullptr);
  g_covered.insert("tp_last_error");
  StringOfInt("tp_status_string", tp_status_string);
  StringOfInt("tp_state_rule_string", tp_state_rule_string);
  StringOfInt("tp_state_rule_name", tp_state_rule_name);
  StringOfInt("tp_plan_status_string", tp_plan_status_string);
  ++g_calls;
  EXPECT_STRNE(tp_flight_log_header(), "");
  g_covered.insert("tp_flight_log_header");
  ++g_calls;
  EXPECT_STRNE(tp_flight_rope_log_header(), "");
  g_covered.insert("tp_flight_rope_log_header");
}

void FreeNullIsANoOp() {
  tp_scene_free(nullptr);
  tp_path_free(nullptr);
  tp_trajectory_free(nullptr);
  tp_sync_free(nullptr);
  tp_mpc_free(nullptr);
  tp_flight_free(nullptr);
  tp_cancel_free(nullptr);
  g_calls += 7;
  for (const char* fn : {"tp_scene_free", "tp_path_free", "tp_trajectory_free", "tp_sync_free",
                         "tp_mpc_free", "tp_flight_free", "tp_cancel_free"})
    g_covered.insert(fn);
}

void Rope() {
  const std::string cat = "tp_catenary_solve", pts = "tp_rope_points";
  Run(cat, "p1=NULL", Want::kNull,
      [](Outs& o) { return tp_catenary_solve(nullptr, kP2, kRope, o.As<tp_catenary>()); });
  Run(cat, "p2=NULL", Want::kNull,
      [](Outs& o) { return tp_catenary_solve(kP1, nullptr, kRope, o.As<tp_catenary>()); });
  Run(cat, "out=NULL", Want::kNull,
      [](Outs&) { return tp_catenary_solve(kP1, kP2, kRope, nullptr); });
  const std::vector<double> p1(kP1, kP1 + 3), p2(kP2, kP2 + 3);
  SweepArray(cat, "p1", p1, kNonFinite, Want::kInvalid, [](Outs& o, const double* a) {
    return tp_catenary_solve(a, kP2, kRope, o.As<tp_catenary>());
  });
  SweepArray(cat, "p2", p2, kEdge, Want::kMaybe, [](Outs& o, const double* a) {
    return tp_catenary_solve(kP1, a, kRope, o.As<tp_catenary>());
  });
  Sweep(cat, "length", Join(kNonFinite, {0.0, -1.0, -1e300, 1e-300}), Want::kError,
        [](Outs& o, double x) { return tp_catenary_solve(kP1, kP2, x, o.As<tp_catenary>()); });
  Sweep(cat, "length", {1e300, 1e6}, Want::kMaybe,
        [](Outs& o, double x) { return tp_catenary_solve(kP1, kP2, x, o.As<tp_catenary>()); });
  Run(cat, "p1=p2", Want::kMaybe,
      [](Outs& o) { return tp_catenary_solve(kP1, kP1, kRope, o.As<tp_catenary>()); });

  for (size_t n : {size_t{0}, size_t{1}, size_t{10000001}, SIZE_MAX}) {
    Run(pts, "n=" + std::to_string(n), Want::kInvalid,
        [n](Outs& o) { return tp_rope_points(kP1, kP2, kRope, n, o.Doubles(), 4, o.Size(0)); });
  }
  for (size_t capacity : {size_t{0}, size_t{1}}) {
    Run(pts, "capacity=" + std::to_string(capacity), Want::kTooSmall, [capacity](Outs& o) {
      return tp_rope_points(kP1, kP2, kRope, 4, o.Doubles(), capacity, o.Size(0));
    });
  }
  Run(pts, "out_xyz=NULL", Want::kNull,
      [](Outs& o) { return tp_rope_points(kP1, kP2, kRope, 4, nullptr, 4, o.Size(0)); });
  Run(pts, "p1=NULL", Want::kNull,
      [](Outs& o) { return tp_rope_points(nullptr, kP2, kRope, 4, o.Doubles(), 4, nullptr); });
  Run(pts, "p2=NULL", Want::kNull,
      [](Outs& o) { return tp_rope_points(kP1, nullptr, kRope, 4, o.Doubles(), 4, nullptr); });
  Run(pts, "required=NULL", Want::kOk,
      [](Outs& o) { return tp_rope_points(kP1, kP2, kRope, 4, o.Doubles(), 4, nullptr); });
  Sweep(pts, "length", Join(kNonFinite, {0.0, -1.0, 1e-300}), Want::kError,
        [](Outs& o, double x) { return tp_rope_points(kP1, kP2, x, 4, o.Doubles(), 4, nullptr); });
  Sweep(pts, "length", {1e300}, Want::kMaybe,
        [](Outs& o, double x) { return tp_rope_points(kP1, kP2, x, 4, o.Doubles(), 4, nullptr); });
  SweepArray(pts, "p1", std::vector<double>(kP1, kP1 + 3), Join(kNonFinite, kEdge), Want::kMaybe,
             [](Outs& o, const double* a) {
               return tp_rope_points(a, kP2, kRope, 4, o.Doubles(), 4, nullptr);
             });
}

void Formation() {
  const std::string compose = "tp_formation_compose", decompose = "tp_formation_decompose",
                    limits = "tp_formation_check_limits";
  Run(compose, "p1=NULL", Want::kNull,
      [](Outs& o) { return tp_formation_compose(nullptr, kP2, o.Doubles()); });
  Run(compose, "p2=NULL", Want::kNull,
      [](Outs& o) { return tp_formation_compose(kP1, nullptr, o.Doubles()); });
  Run(compose, "out_state=NULL", Want::kNull,
      [](Outs&) { return tp_formation_compose(kP1, kP2, nullptr); });
  Run(compose, "p1=p2", Want::kInvalid,
      [](Outs& o) { return tp_formation_compose(kP1, kP1, o.Doubles()); });
  SweepArray(compose, "p1", std::vector<double>(kP1, kP1 + 3), kNonFinite, Want::kInvalid,
             [](Outs& o, const double* a) { return tp_formation_compose(a, kP2, o.Doubles()); });
  SweepArray(compose, "p2", std::vector<double>(kP2, kP2 + 3), kEdge, Want::kMaybe,
             [](Outs& o, const double* a) { return tp_formation_compose(kP1, a, o.Doubles()); });

  Run(decompose, "state=NULL", Want::kNull,
      [](Outs& o) { return tp_formation_decompose(nullptr, o.Doubles(), o.Doubles(1)); });
  Run(decompose, "out_p1=NULL", Want::kNull,
      [](Outs& o) { return tp_formation_decompose(kState.data(), nullptr, o.Doubles(1)); });
  Run(decompose, "out_p2=NULL", Want::kNull,
      [](Outs& o) { return tp_formation_decompose(kState.data(), o.Doubles(), nullptr); });
  const auto decompose_call = [](Outs& o, const double* s) {
    return tp_formation_decompose(s, o.Doubles(), o.Doubles(1));
  };
  SweepArray(decompose, "state", kState, kNonFinite, Want::kInvalid, decompose_call);
  for (double d : {0.0, -0.0, -1.0, -1e-300}) {
    std::vector<double> s = kState;
    s[4] = d;
    Run(decompose, "d=" + Fmt(d), Want::kInvalid, [&](Outs& o) {
      const int status = decompose_call(o, s.data());
      EXPECT_NE(std::string(tp_last_error()).find("state[4]"), std::string::npos);
      return status;
    });
  }
  for (double theta : {-1.6, 1.6, 3.0, -1e300}) {
    std::vector<double> s = kState;
    s[5] = theta;
    Run(decompose, "theta=" + Fmt(theta), Want::kInvalid,
        [&](Outs& o) { return decompose_call(o, s.data()); });
  }
  for (double theta : {-M_PI / 2, M_PI / 2}) {
    std::vector<double> s = kState;
    s[5] = theta;
    Run(decompose, "theta=" + Fmt(theta), Want::kOk,
        [&](Outs& o) { return decompose_call(o, s.data()); });
  }

  const tp_formation_limits good{0.3, 1.1, -1.0, 1.0};
  Run(limits, "limits=NULL", Want::kNull, [](Outs& o) {
    return tp_formation_check_limits(nullptr, kRope, kState.data(), o.As<int>());
  });
  Run(limits, "state=NULL", Want::kNull,
      [&](Outs& o) { return tp_formation_check_limits(&good, kRope, nullptr, o.As<int>()); });
  Run(limits, "out_rule=NULL", Want::kNull,
      [&](Outs&) { return tp_formation_check_limits(&good, kRope, kState.data(), nullptr); });
  Sweep(limits, "rope_length", Join(kNonFinite, {0.0, -1.0, 1e-300, 0.5}), Want::kInvalid,
        [&](Outs& o, double x) {
          return tp_formation_check_limits(&good, x, kState.data(), o.As<int>());
        });
  SweepArray(limits, "limits", {0.3, 1.1, -1.0, 1.0}, Join(kNonFinite, kHuge), Want::kInvalid,
             [](Outs& o, const double* a) {
               const tp_formation_limits l{a[0], a[1], a[2], a[3]};
               return tp_formation_check_limits(&l, kRope, kState.data(), o.As<int>());
             });
  SweepArray(limits, "state", kState, Join(kNonFinite, kEdge), Want::kOk,
             [&](Outs& o, const double* s) {
               return tp_formation_check_limits(&good, kRope, s, o.As<int>());
             });
}

void Body() {
  const std::string init = "tp_body_options_init", mesh = "tp_body_mesh";
  Run(init, "opts=NULL", Want::kNull,
      [](Outs&) { return tp_body_options_init(nullptr, TP_BODY_OPTIONS_VERSION); });
  for (unsigned version : {0u, 2u, UINT_MAX}) {
    Run(init, "version=" + std::to_string(version), Want::kVersion,
        [version](Outs& o) { return tp_body_options_init(o.As<tp_body_options>(), version); });
  }
  const auto call = [](Outs& o, const double* state, double rope, const tp_body_options* opts,
                       size_t vertices, size_t triangles) {
    return tp_body_mesh(state, rope, opts, o.Doubles(), vertices, o.Size(0), o.Ints(), triangles,
                        o.Size(1));
  };
  Run(mesh, "state=NULL", Want::kNull,
      [&](Outs& o) { return call(o, nullptr, kRope, nullptr, 48, 92); });
  Run(mesh, "vertices_xyz=NULL", Want::kNull, [](Outs& o) {
    return tp_body_mesh(kState.data(), kRope, nullptr, nullptr, 48, o.Size(0), o.Ints(), 92,
                        o.Size(1));
  });
  Run(mesh, "triangles=NULL", Want::kNull, [](Outs& o) {
    return tp_body_mesh(kState.data(), kRope, nullptr, o.Doubles(), 48, o.Size(0), nullptr, 92,
                        o.Size(1));
  });
  Run(mesh, "counts=NULL", Want::kOk, [](Outs& o) {
    return tp_body_mesh(kState.data(), kRope, nullptr, o.Doubles(), 48, nullptr, o.Ints(), 92,
                        nullptr);
  });
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run(mesh, "vertex_capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return call(o, kState.data(), kRope, nullptr, c, 92); });
    Run(mesh, "triangle_capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return call(o, kState.data(), kRope, nullptr, 48, c); });
  }
  SweepArray(mesh, "state", kState, kNonFinite, Want::kInvalid,
             [&](Outs& o, const double* s) { return call(o, s, kRope, nullptr, 48, 92); });
  SweepArray(mesh, "state", kState, kEdge, Want::kMaybe,
             [&](Outs& o, const double* s) { return call(o, s, kRope, nullptr, 48, 92); });
  Sweep(mesh, "rope_length", Join(kNonFinite, {0.0, -1.0, 1e-300}), Want::kError,
        [&](Outs& o, double x) { return call(o, kState.data(), x, nullptr, 48, 92); });
  Sweep(mesh, "rope_length", {1e300}, Want::kMaybe,
        [&](Outs& o, double x) { return call(o, kState.data(), x, nullptr, 48, 92); });
  tp_body_options base;
  tp_body_options_init(&base, TP_BODY_OPTIONS_VERSION);
  const std::vector<std::pair<const char*, double tp_body_options::*>> fields = {
      {"uav_radius", &tp_body_options::uav_radius},
      {"horizontal_offset", &tp_body_options::horizontal_offset},
      {"thickness", &tp_body_options::thickness},
      {"vertical_margin", &tp_body_options::vertical_margin}};
  for (const auto& [name, field] : fields) {
    const auto with = [&, f = field](Outs& o, double x) {
      tp_body_options b = base;
      b.*f = x;
      return call(o, kState.data(), kRope, &b, 48, 92);
    };
    Sweep(mesh, std::string("opts->") + name, Join(kNonFinite, {-1.0}), Want::kInvalid, with);
    // ValidateBodyParams (core/geometry) has no upper bounds yet.
    Sweep(mesh, std::string("opts->") + name, {1e300}, Want::kInvalid, with);
  }
  SweepInts(mesh, "opts->directions", {INT_MIN, -1, 0, 7, 257, INT_MAX}, Want::kInvalid,
            [&](Outs& o, int x) {
              tp_body_options b = base;
              b.directions = x;
              return call(o, kState.data(), kRope, &b, 1024, 2048);
            });
  for (unsigned version : {0u, 2u}) {
    Run(mesh, "opts->version=" + std::to_string(version), Want::kVersion, [&](Outs& o) {
      tp_body_options b = base;
      b.version = version;
      return call(o, kState.data(), kRope, &b, 48, 92);
    });
  }
}

void SceneLoad() {
  const std::string fn = "tp_scene_load";
  Run(fn, "out=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_load(nullptr, fixture_->scenario_file.c_str()); });
  Run(fn, "path=NULL", Want::kNull,
      [](Outs& o) { return tp_scene_load(o.Handle<tp_scene>(0, tp_scene_free), nullptr); });
  const std::string tunnel = Repo() + "scenarios/tunnel/";
  for (const std::string& path : {std::string(""), std::string("/nonexistent/x.yaml"), tunnel,
                                  Repo() + "capi/tetherplan.h", tunnel + "tunnel.stl"}) {
    Run(fn, "path=" + path, Want::kError,
        [&](Outs& o) { return tp_scene_load(o.Handle<tp_scene>(0, tp_scene_free), path.c_str()); });
  }
  // The tunnel scenario with one hostile key each.
  std::ifstream in(fixture_->scenario_file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string yaml = text.str();
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"rope_length: 1.2", "rope_length: .nan"},
      {"rope_length: 1.2", "rope_length: 1e300"},
      {"rope_length: 1.2", "rope_length: -1"},
      {"uav_radius: 0.08", "uav_radius: 1e300"},
      {"thickness: 0.1", "thickness: .inf"},
      {"max: [3.5, 3.0, 3.0]", "max: [-3.5, 3.0, 3.0]"},
      {"max: [3.5, 3.0, 3.0]", "max: [1e300, 3.0, 3.0]"},
      {"distance: [0.3, 1.1]", "distance: [1.1, 0.3]"},
      {"theta_deg: [-60.0, 60.0]", "theta_deg: [-600.0, 60.0]"},
      {"time_limit_s: 10.0", "time_limit_s: 1e300"},
      {"time_limit_s: 10.0", "time_limit_s: -1"},
      {"seed: 1", "seed: -1"},
      {"seed: 1", "seed: 1e300"},
      {"algorithm: rrt", "algorithm: nope"},
      {"scale: 1.0", "scale: 1e300"},
      {"scale: 1.0", "scale: 0"},
      {"mesh: ground.stl", "mesh: missing.stl"},
      {"start: [-1.0, 1.2, 1.9, 90.0, 0.7, 0.0]", "start: [-1.0, 1.2, 1.9, 90.0, -0.7, 0.0]"},
      {"start: [-1.0, 1.2, 1.9, 90.0, 0.7, 0.0]", "start: [1e300, 1.2, 1.9, 90.0, 0.7, 0.0]"},
      {"start: [-1.0, 1.2, 1.9, 90.0, 0.7, 0.0]", "start: [-1.0, 1.2]"},
      {"name: tunnel", "name: [1, 2"},
  };
  for (const auto& [from, to] : edits) {
    std::string edited = yaml;
    const std::size_t at = edited.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    edited.replace(at, from.size(), to);
    const std::string file = tunnel + "bad_input_test.yaml";
    std::ofstream(file) << edited;
    Run(fn, to, Want::kError,
        [&](Outs& o) { return tp_scene_load(o.Handle<tp_scene>(0, tp_scene_free), file.c_str()); });
    std::remove(file.c_str());
  }
}

void SceneQueries() {
  const tp_scene* scene = fixture_->scene;
  Run("tp_scene_check", "scene=NULL", Want::kNull,
      [](Outs& o) { return tp_scene_check(nullptr, kState.data(), o.As<int>()); });
  Run("tp_scene_check", "state=NULL", Want::kNull,
      [&](Outs& o) { return tp_scene_check(scene, nullptr, o.As<int>()); });
  Run("tp_scene_check", "out_rule=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_check(scene, kState.data(), nullptr); });
  SweepArray("tp_scene_check", "state", kState, Join(kNonFinite, kEdge), Want::kOk,
             [&](Outs& o, const double* s) { return tp_scene_check(scene, s, o.As<int>()); });

  const std::string many = "tp_scene_check_many";
  Run(many, "scene=NULL", Want::kNull,
      [](Outs& o) { return tp_scene_check_many(nullptr, kState.data(), 1, o.As<int>()); });
  Run(many, "states=NULL", Want::kNull,
      [&](Outs& o) { return tp_scene_check_many(scene, nullptr, 1, o.As<int>()); });
  Run(many, "out_rules=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_check_many(scene, kState.data(), 1, nullptr); });
  Run(many, "n=0", Want::kOk,
      [&](Outs& o) { return tp_scene_check_many(scene, kState.data(), 0, o.As<int>()); });
  SweepArray(
      many, "states", kState, Join(kNonFinite, kEdge), Want::kOk,
      [&](Outs& o, const double* s) { return tp_scene_check_many(scene, s, 1, o.As<int>()); });

  Run("tp_scene_get_info", "scene=NULL", Want::kNull,
      [](Outs& o) { return tp_scene_get_info(nullptr, o.As<tp_scene_info>()); });
  Run("tp_scene_get_info", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_get_info(scene, nullptr); });

  const std::string name = "tp_scene_name";
  Run(name, "scene=NULL", Want::kNull,
      [](Outs& o) { return tp_scene_name(nullptr, o.Text(), 64, o.Size(0)); });
  Run(name, "name=NULL", Want::kNull,
      [&](Outs& o) { return tp_scene_name(scene, nullptr, 64, o.Size(0)); });
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run(name, "capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return tp_scene_name(scene, o.Text(), c, o.Size(0)); });
  }
  Run(name, "required=NULL", Want::kOk,
      [&](Outs& o) { return tp_scene_name(scene, o.Text(), 64, nullptr); });

  const std::string obstacle = "tp_scene_obstacle_mesh";
  const auto mesh = [&](Outs& o, const tp_scene* s, size_t index, size_t vc, size_t tc) {
    return tp_scene_obstacle_mesh(s, index, o.Doubles(), vc, o.Size(0), o.Ints(), tc, o.Size(1));
  };
  Run(obstacle, "scene=NULL", Want::kNull, [&](Outs& o) { return mesh(o, nullptr, 0, 9, 9); });
  for (size_t index : {size_t{2}, size_t{99}, SIZE_MAX}) {
    Run(obstacle, "index=" + std::to_string(index), Want::kInvalid,
        [&](Outs& o) { return mesh(o, scene, index, 1000, 1000); });
  }
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run(obstacle, "vertex_capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return mesh(o, scene, 0, c, 1000); });
    Run(obstacle, "triangle_capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return mesh(o, scene, 0, 1000, c); });
  }
  Run(obstacle, "vertices_xyz=NULL", Want::kNull, [&](Outs& o) {
    return tp_scene_obstacle_mesh(scene, 0, nullptr, 1000, o.Size(0), o.Ints(), 1000, o.Size(1));
  });
  Run(obstacle, "triangles=NULL", Want::kNull, [&](Outs& o) {
    return tp_scene_obstacle_mesh(scene, 0, o.Doubles(), 1000, o.Size(0), nullptr, 1000, o.Size(1));
  });

  const std::string report = "tp_scene_obstacle_report";
  Run(report, "scene=NULL", Want::kNull,
      [](Outs& o) { return tp_scene_obstacle_report(nullptr, 0, o.As<tp_obstacle_report>()); });
  Run(report, "out=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_obstacle_report(scene, 0, nullptr); });
  for (size_t index : {size_t{2}, size_t{99}, SIZE_MAX}) {
    Run(report, "index=" + std::to_string(index), Want::kInvalid, [&](Outs& o) {
      return tp_scene_obstacle_report(scene, index, o.As<tp_obstacle_report>());
    });
  }
  Run(report, "index=1", Want::kOk,
      [&](Outs& o) { return tp_scene_obstacle_report(scene, 1, o.As<tp_obstacle_report>()); });

  const std::string margin = "tp_scene_with_margin";
  Run(margin, "scene=NULL", Want::kNull, [](Outs& o) {
    return tp_scene_with_margin(nullptr, 0.01, o.Handle<tp_scene>(0, tp_scene_free));
  });
  Run(margin, "out=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_with_margin(scene, 0.01, nullptr); });
  const auto grow = [&](Outs& o, double x) {
    return tp_scene_with_margin(scene, x, o.Handle<tp_scene>(0, tp_scene_free));
  };
  Sweep(margin, "margin", Join(kNonFinite, {-1.0, -1e-300, -1e300}), Want::kInvalid, grow);
  // Scene::WithMargin (core/world) has no upper bound yet.
  Sweep(margin, "margin", {1e300}, Want::kInvalid, grow);
  Sweep(margin, "margin", {0.0, 1e-300}, Want::kOk, [&](Outs& o, double x) {
    return tp_scene_with_margin(scene, x, o.Handle<tp_scene>(0, tp_scene_free));
  });
}

// The plan options fields, for sweeps.
struct PlanField {
  const char* name;
  double tp_plan_options::*field;
  std::vector<double> invalid;
  std::vector<double> out_of_range;  // finite but beyond the documented bounds
};

void Planning() {
  const tp_scene* scene = fixture_->scene;
  Run("tp_plan_options_init", "opts=NULL", Want::kNull,
      [](Outs&) { return tp_plan_options_init(nullptr, TP_PLAN_OPTIONS_VERSION); });
  for (unsigned version : {0u, 4u, UINT_MAX}) {
    Run("tp_plan_options_init", "version=" + std::to_string(version), Want::kVersion,
        [version](Outs& o) { return tp_plan_options_init(o.As<tp_plan_options>(), version); });
  }
  Run("tp_scene_plan_options", "scene=NULL", Want::kNull, [](Outs& o) {
    o.As<tp_plan_options>()->version = TP_PLAN_OPTIONS_VERSION;
    o.Ready();
    return tp_scene_plan_options(nullptr, o.As<tp_plan_options>());
  });
  Run("tp_scene_plan_options", "opts=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_plan_options(scene, nullptr); });
  Run("tp_scene_plan_options", "version=garbage", Want::kVersion,
      [&](Outs& o) { return tp_scene_plan_options(scene, o.As<tp_plan_options>()); });

  tp_plan_options base;
  base.version = TP_PLAN_OPTIONS_VERSION;
  tp_scene_plan_options(scene, &base);
  base.time_limit = 2.0;
  base.simplify_time = 0.2;
  // Every sweep plans on a check budget, so that valid values end quickly too.
  const auto plan = [&](Outs& o, const tp_plan_options* opts, long long budget = 2000) {
    return tp_plan_with_budget(scene, opts, budget, o.Handle<tp_path>(0, tp_path_free));
  };
  for (const std::string fn : {"tp_plan", "tp_plan_with_budget"}) {
    const auto call = [&](Outs& o, const tp_scene* s, const tp_plan_options* opts,
                          bool with_out) -> int {
      tp_path** out = with_out ? o.Handle<tp_path>(0, tp_path_free) : nullptr;
      return fn == "tp_plan" ? tp_plan(s, opts, out) : tp_plan_with_budget(s, opts, 2000, out);
    };
    Run(fn, "scene=NULL", Want::kNull, [&](Outs& o) { return call(o, nullptr, &base, true); });
    Run(fn, "out_path=NULL", Want::kNull, [&](Outs& o) { return call(o, scene, &base, false); });
    for (unsigned version : {0u, 4u}) {
      Run(fn, "opts->version=" + std::to_string(version), Want::kVersion, [&](Outs& o) {
        tp_plan_options p = base;
        p.version = version;
        return call(o, scene, &p, true);
      });
    }
    for (const char* algorithm : {static_cast<const char*>(nullptr), "", "nope", "RRT"}) {
      Run(fn, std::string("algorithm=") + (algorithm ? algorithm : "NULL"), Want::kError,
          [&](Outs& o) {
            tp_plan_options p = base;
            p.algorithm = algorithm;
            return call(o, scene, &p, true);
          });
    }
  }
  const std::vector<PlanField> fields = {
      {"time_limit", &tp_plan_options::time_limit, Join(kNonFinite, {0.0, -1.0, -1e300}), {1e300}},
      {"motion_resolution",
       &tp_plan_options::motion_resolution,
       Join(kNonFinite, {0.0, -1.0, -1e300}),
       {1e-300, 1e300}},
      {"simplify_time", &tp_plan_options::simplify_time, Join(kNonFinite, {-1.0, -1e300}), {1e300}},
  };
  for (const PlanField& f : fields) {
    const auto with = [&](Outs& o, double x) {
      tp_plan_options p = base;
      p.*(f.field) = x;
      return plan(o, &p);
    };
    Sweep("tp_plan_with_budget", f.name, f.invalid, Want::kInvalid, with);
    Sweep("tp_plan_with_budget", f.name, f.out_of_range, Want::kInvalid, with);
  }
  for (long long budget : {-1LL, LLONG_MIN}) {
    Run("tp_plan_with_budget", "max_checks=" + std::to_string(budget), Want::kInvalid,
        [&](Outs& o) { return plan(o, &base, budget); });
  }
  Run("tp_plan_with_budget", "max_checks=1", Want::kOk, [&](Outs& o) { return plan(o, &base, 1); });
  tp_plan_options override_endpoints = base;
  override_endpoints.override_endpoints = 1;
  SweepArray("tp_plan_with_budget", "opts->start", std::vector<double>(base.start, base.start + 6),
             kNonFinite, Want::kInvalid, [&](Outs& o, const double* s) {
               tp_plan_options p = override_endpoints;
               std::copy(s, s + 6, p.start);
               return plan(o, &p);
             });
  SweepArray("tp_plan_with_budget", "opts->goal", std::vector<double>(base.goal, base.goal + 6),
             kEdge, Want::kOk, [&](Outs& o, const double* s) {
               tp_plan_options p = override_endpoints;
               std::copy(s, s + 6, p.goal);
               return plan(o, &p);
             });
}

void Paths() {
  const tp_scene* scene = fixture_->scene;
  const tp_path* path = fixture_->solved;
  const std::string from = "tp_path_from_formation";
  const std::vector<double> two = {0, 0, 1, 0, 0.7, 0, 0.1, 0, 1, 0, 0.7, 0};
  const auto make = [&](Outs& o, const tp_scene* s, const double* f, size_t n, double res) {
    return tp_path_from_formation(s, f, n, res, o.Handle<tp_path>(0, tp_path_free));
  };
  Run(from, "scene=NULL", Want::kNull,
      [&](Outs& o) { return make(o, nullptr, two.data(), 2, 0.01); });
  Run(from, "formation=NULL", Want::kNull,
      [&](Outs& o) { return make(o, scene, nullptr, 2, 0.01); });
  Run(from, "out_path=NULL", Want::kNull,
      [&](Outs&) { return tp_path_from_formation(scene, two.data(), 2, 0.01, nullptr); });
  for (size_t n : {size_t{0}, size_t{1}}) {
    Run(from, "n=" + std::to_string(n), Want::kInvalid,
        [&](Outs& o) { return make(o, scene, two.data(), n, 0.01); });
  }
  Sweep(from, "motion_resolution", Join(kNonFinite, {0.0, -1.0, 1e-300, 1e300, -1e300}),
        Want::kInvalid, [&](Outs& o, double x) { return make(o, scene, two.data(), 2, x); });
  SweepArray(from, "formation", two, Join(kNonFinite, kHuge), Want::kInvalid,
             [&](Outs& o, const double* f) { return make(o, scene, f, 2, 0.01); });
  SweepArray(from, "formation", two, {0.0, -1.0, 1e-300}, Want::kMaybe,
             [&](Outs& o, const double* f) { return make(o, scene, f, 2, 0.01); });

  Run("tp_path_outcome", "path=NULL", Want::kNull,
      [](Outs& o) { return tp_path_outcome(nullptr, o.As<int>(), o.As<int>(8)); });
  Run("tp_path_outcome", "out_status=NULL", Want::kNull,
      [&](Outs& o) { return tp_path_outcome(path, nullptr, o.As<int>(8)); });
  Run("tp_path_outcome", "out_failed_rule=NULL", Want::kOk,
      [&](Outs& o) { return tp_path_outcome(path, o.As<int>(), nullptr); });
  Run("tp_path_stats", "path=NULL", Want::kNull,
      [](Outs& o) { return tp_path_stats(nullptr, o.As<tp_plan_stats>()); });
  Run("tp_path_stats", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_path_stats(path, nullptr); });
  Run("tp_path_seed", "path=NULL", Want::kNull,
      [](Outs& o) { return tp_path_seed(nullptr, o.As<uint32_t>()); });
  Run("tp_path_seed", "out_seed=NULL", Want::kNull,
      [&](Outs&) { return tp_path_seed(path, nullptr); });
  Run("tp_path_seed", "ok", Want::kOk,
      [&](Outs& o) { return tp_path_seed(path, o.As<uint32_t>()); });

  Run("tp_path_formation", "path=NULL", Want::kNull,
      [](Outs& o) { return tp_path_formation(nullptr, o.Doubles(), 100, o.Size(0)); });
  Run("tp_path_formation", "out=NULL", Want::kNull,
      [&](Outs& o) { return tp_path_formation(path, nullptr, 100, o.Size(0)); });
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run("tp_path_formation", "capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return tp_path_formation(path, o.Doubles(), c, o.Size(0)); });
    Run("tp_path_uav", "capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return tp_path_uav(path, 1, o.Doubles(), c, o.Size(0)); });
  }
  Run("tp_path_uav", "path=NULL", Want::kNull,
      [](Outs& o) { return tp_path_uav(nullptr, 1, o.Doubles(), 100, o.Size(0)); });
  Run("tp_path_uav", "out=NULL", Want::kNull,
      [&](Outs& o) { return tp_path_uav(path, 2, nullptr, 100, o.Size(0)); });
  SweepInts("tp_path_uav", "uav", {INT_MIN, -1, 0, 3, INT_MAX}, Want::kInvalid,
            [&](Outs& o, int uav) { return tp_path_uav(path, uav, o.Doubles(), 100, o.Size(0)); });

  Run("tp_path_save_json", "path=NULL", Want::kNull,
      [](Outs&) { return tp_path_save_json(nullptr, "/tmp/x.json"); });
  Run("tp_path_save_json", "file=NULL", Want::kNull,
      [&](Outs&) { return tp_path_save_json(path, nullptr); });
  for (const char* file : {"", "/nonexistent/dir/path.json", "/"}) {
    Run("tp_path_save_json", std::string("file=") + file, Want::kIo,
        [&](Outs&) { return tp_path_save_json(path, file); });
  }

  Run("tp_path_provenance_get", "path=NULL", Want::kNull, [](Outs& o) {
    o.As<tp_path_provenance>()->version = TP_PATH_PROVENANCE_VERSION;
    o.Ready();
    return tp_path_provenance_get(nullptr, o.As<tp_path_provenance>());
  });
  Run("tp_path_provenance_get", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_path_provenance_get(path, nullptr); });
  Run("tp_path_provenance_get", "version=garbage", Want::kVersion,
      [&](Outs& o) { return tp_path_provenance_get(path, o.As<tp_path_provenance>()); });
  for (unsigned int version : {0u, TP_PATH_PROVENANCE_VERSION + 1u}) {
    Run("tp_path_provenance_get", "version=" + std::to_string(version), Want::kVersion,
        [&](Outs& o) {
          o.As<tp_path_provenance>()->version = version;
          o.Ready();
          return tp_path_provenance_get(path, o.As<tp_path_provenance>());
        });
  }
}

void Trajectories() {
  const std::string create = "tp_trajectory_create";
  const auto make = [](Outs& o, const double* w, size_t n, const double* d) {
    return tp_trajectory_create(o.Handle<tp_trajectory>(0, tp_trajectory_free), w, n, d);
  };
  Run(create, "out=NULL", Want::kNull, [](Outs&) {
    return tp_trajectory_create(nullptr, kWaypoints1.data(), 3, kDurations.data());
  });
  Run(create, "waypoints=NULL", Want::kNull,
      [&](Outs& o) { return make(o, nullptr, 3, kDurations.data()); });
  Run(create, "durations=NULL", Want::kNull,
      [&](Outs& o) { return make(o, kWaypoints1.data(), 3, nullptr); });
  for (size_t n : {size_t{0}, size_t{1}}) {
    Run(create, "n=" + std::to_string(n), Want::kInvalid,
        [&](Outs& o) { return make(o, kWaypoints1.data(), n, kDurations.data()); });
  }
  SweepArray(create, "waypoints", kWaypoints1, Join(kNonFinite, Join(kHuge, {1e4 + 1})),
             Want::kInvalid,
             [&](Outs& o, const double* w) { return make(o, w, 3, kDurations.data()); });
  SweepArray(create, "waypoints", kWaypoints1, {0.0, -1.0, 1e-300, 1e4, -1e4}, Want::kOk,
             [&](Outs& o, const double* w) { return make(o, w, 3, kDurations.data()); });
  SweepArray(create, "durations", kDurations,
             Join(kNonFinite, {0.0, -1.0, 1e-300, 1e300, -1e300, 9e-4, 1.1e5}), Want::kInvalid,
             [&](Outs& o, const double* d) { return make(o, kWaypoints1.data(), 3, d); });
  for (const std::vector<double>& d : std::vector<std::vector<double>>{{1e-3, 1e-3}, {1e5, 1e5}}) {
    Run(create, "durations=" + Fmt(d[0]) + "," + Fmt(d[1]), Want::kOk,
        [&](Outs& o) { return make(o, kWaypoints1.data(), 3, d.data()); });
  }
  // Within the bounds, but too unequal for an accurate solve.
  for (const std::vector<double>& d : std::vector<std::vector<double>>{{1.0, 1e5}, {1e-3, 1e5}}) {
    Run(create, "durations=" + Fmt(d[0]) + "," + Fmt(d[1]), Want::kInvalid,
        [&](Outs& o) { return make(o, kWaypoints1.data(), 3, d.data()); });
  }

  const tp_trajectory* t = fixture_->leader;
  Run("tp_trajectory_duration", "trajectory=NULL", Want::kNull,
      [](Outs& o) { return tp_trajectory_duration(nullptr, o.Doubles()); });
  Run("tp_trajectory_duration", "out_duration=NULL", Want::kNull,
      [&](Outs&) { return tp_trajectory_duration(t, nullptr); });
  const std::string eval = "tp_trajectory_evaluate";
  const double times[2] = {0.0, 0.5};
  Run(eval, "trajectory=NULL", Want::kNull,
      [&](Outs& o) { return tp_trajectory_evaluate(nullptr, times, 2, 0, o.Doubles()); });
  Run(eval, "times=NULL", Want::kNull,
      [&](Outs& o) { return tp_trajectory_evaluate(t, nullptr, 2, 0, o.Doubles()); });
  Run(eval, "out=NULL", Want::kNull,
      [&](Outs&) { return tp_trajectory_evaluate(t, times, 2, 0, nullptr); });
  Run(eval, "n=0", Want::kOk,
      [&](Outs& o) { return tp_trajectory_evaluate(t, times, 0, 0, o.Doubles()); });
  SweepInts(eval, "derivative", {INT_MIN, -1, 8, INT_MAX}, Want::kInvalid,
            [&](Outs& o, int k) { return tp_trajectory_evaluate(t, times, 2, k, o.Doubles()); });
  SweepArray(eval, "times", {0.0, 0.5}, kNonFinite, Want::kInvalid, [&](Outs& o, const double* x) {
    return tp_trajectory_evaluate(t, x, 2, 0, o.Doubles());
  });
  SweepArray(eval, "times", {0.0, 0.5}, kEdge, Want::kOk, [&](Outs& o, const double* x) {
    return tp_trajectory_evaluate(t, x, 2, 7, o.Doubles());
  });
  Run("tp_trajectory_durations", "trajectory=NULL", Want::kNull,
      [](Outs& o) { return tp_trajectory_durations(nullptr, o.Doubles(), 8, o.Size(0)); });
  Run("tp_trajectory_durations", "out=NULL", Want::kNull,
      [&](Outs& o) { return tp_trajectory_durations(t, nullptr, 8, o.Size(0)); });
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run("tp_trajectory_durations", "capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return tp_trajectory_durations(t, o.Doubles(), c, o.Size(0)); });
  }

  const std::string pieces = "tp_trajectory_pieces";
  Run(pieces, "trajectory=NULL", Want::kNull,
      [](Outs& o) { return tp_trajectory_pieces(nullptr, o.Doubles(), 8, o.Size(0)); });
  Run(pieces, "out=NULL", Want::kNull,
      [&](Outs& o) { return tp_trajectory_pieces(t, nullptr, 8, o.Size(0)); });
  Run(pieces, "count=NULL", Want::kOk,
      [&](Outs& o) { return tp_trajectory_pieces(t, o.Doubles(), 8, nullptr); });
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run(pieces, "capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return tp_trajectory_pieces(t, o.Doubles(), c, o.Size(0)); });
  }
  Run(pieces, "capacity=0,out=NULL", Want::kTooSmall,
      [&](Outs& o) { return tp_trajectory_pieces(t, nullptr, 0, o.Size(0)); });

  const std::string pair = "tp_trajectory_pair_create";
  const auto make_pair = [](Outs& o, bool out1, bool out2, const double* w1, const double* w2,
                            size_t n, double v, double a) {
    return tp_trajectory_pair_create(
        out1 ? o.Handle<tp_trajectory>(0, tp_trajectory_free) : nullptr,
        out2 ? o.Handle<tp_trajectory>(1, tp_trajectory_free) : nullptr, w1, w2, n, v, a);
  };
  const double* w1 = kWaypoints1.data();
  const double* w2 = kWaypoints2.data();
  Run(pair, "out_uav1=NULL", Want::kNull,
      [&](Outs& o) { return make_pair(o, false, true, w1, w2, 3, 1, 2); });
  Run(pair, "out_uav2=NULL", Want::kNull,
      [&](Outs& o) { return make_pair(o, true, false, w1, w2, 3, 1, 2); });
  Run(pair, "waypoints1=NULL", Want::kNull,
      [&](Outs& o) { return make_pair(o, true, true, nullptr, w2, 3, 1, 2); });
  Run(pair, "waypoints2=NULL", Want::kNull,
      [&](Outs& o) { return make_pair(o, true, true, w1, nullptr, 3, 1, 2); });
  for (size_t n : {size_t{0}, size_t{1}}) {
    Run(pair, "n=" + std::to_string(n), Want::kInvalid,
        [&](Outs& o) { return make_pair(o, true, true, w1, w2, n, 1, 2); });
  }
  const std::vector<double> bad_limits = Join(kNonFinite, {0.0, -1.0, 1e-300, 1e300, -1e300});
  Sweep(pair, "v_max", Join(bad_limits, {1.1e3}), Want::kInvalid,
        [&](Outs& o, double v) { return make_pair(o, true, true, w1, w2, 3, v, 2); });
  Sweep(pair, "a_max", Join(bad_limits, {1.1e4}), Want::kInvalid,
        [&](Outs& o, double a) { return make_pair(o, true, true, w1, w2, 3, 1, a); });
  Sweep(pair, "v_max", {1e-3, 1e3}, Want::kMaybe,
        [&](Outs& o, double v) { return make_pair(o, true, true, w1, w2, 3, v, 2); });
  Sweep(pair, "a_max", {1e-3, 1e4}, Want::kMaybe,
        [&](Outs& o, double a) { return make_pair(o, true, true, w1, w2, 3, 1, a); });
  SweepArray(pair, "waypoints2", kWaypoints2, Join(kNonFinite, kHuge), Want::kInvalid,
             [&](Outs& o, const double* w) { return make_pair(o, true, true, w1, w, 3, 1, 2); });
  SweepArray(pair, "waypoints1", kWaypoints1, {0.0, -1.0, 1e4, -1e4}, Want::kMaybe,
             [&](Outs& o, const double* w) { return make_pair(o, true, true, w, w2, 3, 1, 2); });
  // The farthest waypoints at the lowest limits: segments beyond the duration bound.
  const std::vector<double> far = {-1e4, -1e4, -1e4, 1e4, 1e4, 1e4};
  Run(pair, "far waypoints, slow", Want::kInvalid,
      [&](Outs& o) { return make_pair(o, true, true, far.data(), far.data(), 2, 1e-3, 1e-3); });
}

void Sync() {
  const std::string create = "tp_sync_create";
  const tp_trajectory* a = fixture_->leader;
  const tp_trajectory* b = fixture_->follower;
  Run(create, "out=NULL", Want::kNull, [&](Outs&) { return tp_sync_create(nullptr, a, b, 1e-9); });
  Run(create, "leader=NULL", Want::kNull, [&](Outs& o) {
    return tp_sync_create(o.Handle<tp_sync>(0, tp_sync_free), nullptr, b, 1e-9);
  });
  Run(create, "follower=NULL", Want::kNull, [&](Outs& o) {
    return tp_sync_create(o.Handle<tp_sync>(0, tp_sync_free), a, nullptr, 1e-9);
  });
  Sweep(create, "tolerance", Join(kNonFinite, {0.0, -1.0, -1e300}), Want::kInvalid,
        [&](Outs& o, double x) {
          return tp_sync_create(o.Handle<tp_sync>(0, tp_sync_free), a, b, x);
        });
  Sweep(create, "tolerance", {1e-300, 1e300}, Want::kMaybe, [&](Outs& o, double x) {
    return tp_sync_create(o.Handle<tp_sync>(0, tp_sync_free), a, b, x);
  });

  const std::string lookup = "tp_sync_lookup";
  tp_sync* sync = fixture_->sync;
  const auto call = [&](Outs& o, tp_sync* s, const double* w) {
    return tp_sync_lookup(s, w, o.Doubles(), o.Doubles(1), o.Ints());
  };
  Run(lookup, "sync=NULL", Want::kNull, [&](Outs& o) { return call(o, nullptr, kP1); });
  Run(lookup, "leader_waypoint=NULL", Want::kNull, [&](Outs& o) { return call(o, sync, nullptr); });
  Run(lookup, "out_time=NULL", Want::kNull,
      [&](Outs& o) { return tp_sync_lookup(sync, kP1, nullptr, o.Doubles(1), o.Ints()); });
  Run(lookup, "out_command=NULL", Want::kNull,
      [&](Outs& o) { return tp_sync_lookup(sync, kP1, o.Doubles(), nullptr, o.Ints()); });
  Run(lookup, "out_exact=NULL", Want::kOk,
      [&](Outs& o) { return tp_sync_lookup(sync, kP1, o.Doubles(), o.Doubles(1), nullptr); });
  SweepArray(lookup, "leader_waypoint", {0, 0, 1}, kNonFinite, Want::kInvalid,
             [&](Outs& o, const double* w) { return call(o, sync, w); });
  SweepArray(lookup, "leader_waypoint", {0, 0, 1}, kEdge, Want::kOk,
             [&](Outs& o, const double* w) { return call(o, sync, w); });
}

// The double fields of tp_mpc_options, for sweeps.
std::vector<std::pair<std::string, double*>> MpcDoubles(tp_mpc_options* m) {
  std::vector<std::pair<std::string, double*>> f = {{"step", &m->step},
                                                    {"thrust_min", &m->thrust_min},
                                                    {"thrust_max", &m->thrust_max},
                                                    {"roll_ref_max", &m->roll_ref_max},
                                                    {"pitch_ref_max", &m->pitch_ref_max},
                                                    {"separation_weight", &m->separation_weight},
                                                    {"separation_min", &m->separation_min},
                                                    {"separation_max", &m->separation_max},
                                                    {"ftol_rel", &m->ftol_rel},
                                                    {"xtol_rel", &m->xtol_rel},
                                                    {"max_time", &m->max_time},
                                                    {"gravity", &m->gravity},
                                                    {"gain_roll", &m->gain_roll},
                                                    {"gain_pitch", &m->gain_pitch},
                                                    {"tau_roll", &m->tau_roll},
                                                    {"tau_pitch", &m->tau_pitch}};
  for (int i = 0; i < 8; ++i) {
    f.emplace_back("state_weight[" + std::to_string(i) + "]", &m->state_weight[i]);
    f.emplace_back("terminal_state_weight[" + std::to_string(i) + "]",
                   &m->terminal_state_weight[i]);
  }
  for (int i = 0; i < 3; ++i) {
    f.emplace_back("input_weight[" + std::to_string(i) + "]", &m->input_weight[i]);
    f.emplace_back("input_rate_weight[" + std::to_string(i) + "]", &m->input_rate_weight[i]);
    f.emplace_back("drag[" + std::to_string(i) + "]", &m->drag[i]);
  }
  return f;
}

// Creates an MPC from `m` and, if that works, solves once from hover (the options may be
// extreme but valid: the solve must not fail internally either).
int CreateAndSolve(Outs& o, const tp_mpc_options& m) {
  tp_mpc** out = o.Handle<tp_mpc>(0, tp_mpc_free);
  const int status = tp_mpc_create(out, &m);
  if (status != TP_OK) return status;
  std::vector<double> reference(8 * (static_cast<size_t>(m.horizon_steps) + 1), 0.0);
  const double x0[8] = {0, 0, 1, 0, 0, 0, 0, 0};
  tp_mpc_solution solution;
  const int solved = tp_mpc_solve(*out, x0, reference.data(), nullptr, &solution);
  EXPECT_NE(solved, TP_ERR_INTERNAL) << tp_last_error();
  return status;
}

void Mpc() {
  Run("tp_mpc_options_init", "opts=NULL", Want::kNull,
      [](Outs&) { return tp_mpc_options_init(nullptr, TP_MPC_OPTIONS_VERSION); });
  for (unsigned version : {0u, 2u, UINT_MAX}) {
    Run("tp_mpc_options_init", "version=" + std::to_string(version), Want::kVersion,
        [version](Outs& o) { return tp_mpc_options_init(o.As<tp_mpc_options>(), version); });
  }
  tp_mpc_options base;
  tp_mpc_options_init(&base, TP_MPC_OPTIONS_VERSION);
  base.horizon_steps = kHorizon;
  const std::string create = "tp_mpc_create";
  Run(create, "out=NULL", Want::kNull, [&](Outs&) { return tp_mpc_create(nullptr, &base); });
  Run(create, "opts=NULL", Want::kNull,
      [](Outs& o) { return tp_mpc_create(o.Handle<tp_mpc>(0, tp_mpc_free), nullptr); });
  for (unsigned version : {0u, 2u}) {
    Run(create, "opts->version=" + std::to_string(version), Want::kVersion, [&](Outs& o) {
      tp_mpc_options m = base;
      m.version = version;
      return tp_mpc_create(o.Handle<tp_mpc>(0, tp_mpc_free), &m);
    });
  }
  tp_mpc_options probe = base;
  for (const auto& [name, pointer] : MpcDoubles(&probe)) {
    const std::ptrdiff_t offset =
        reinterpret_cast<const char*>(pointer) - reinterpret_cast<const char*>(&probe);
    const auto with = [&base, offset](double x) {
      tp_mpc_options m = base;
      *reinterpret_cast<double*>(reinterpret_cast<char*>(&m) + offset) = x;
      return m;
    };
    // +inf is the documented "none" of separation_max.
    Sweep(create, "opts->" + name,
          name == "separation_max" ? std::vector<double>{kNaN, -kInf} : kNonFinite, Want::kInvalid,
          [&](Outs& o, double x) { return CreateAndSolve(o, with(x)); });
    Sweep(create, "opts->" + name, kEdge, Want::kMaybe,
          [&](Outs& o, double x) { return CreateAndSolve(o, with(x)); });
  }
  SweepInts(create, "opts->horizon_steps", {INT_MIN, -1, 0, 10001, INT_MAX}, Want::kInvalid,
            [&](Outs& o, int x) {
              tp_mpc_options m = base;
              m.horizon_steps = x;
              return CreateAndSolve(o, m);
            });
  SweepInts(create, "opts->max_evaluations", {INT_MIN, -1, 0, 1000001, INT_MAX}, Want::kInvalid,
            [&](Outs& o, int x) {
              tp_mpc_options m = base;
              m.max_evaluations = x;
              return CreateAndSolve(o, m);
            });
  SweepInts(create, "opts->algorithm", {INT_MIN, -1, 4, INT_MAX}, Want::kInvalid,
            [&](Outs& o, int x) {
              tp_mpc_options m = base;
              m.algorithm = x;
              return CreateAndSolve(o, m);
            });
  Run(create, "opts->horizon_steps=10000", Want::kOk, [&](Outs& o) {
    tp_mpc_options m = base;
    m.horizon_steps = 10000;
    m.max_evaluations = 2;
    return CreateAndSolve(o, m);
  });

  tp_mpc* mpc = fixture_->mpc;
  const std::string solve = "tp_mpc_solve";
  const std::vector<double> x0 = {0, 0, 1, 0, 0, 0, 0, 0};
  const std::vector<double> reference(8 * (kHorizon + 1), 0.0);
  const std::vector<double> other(3 * (kHorizon + 1), 1.0);
  const auto call = [&](Outs& o, tp_mpc* m, const double* x, const double* r, const double* q) {
    return tp_mpc_solve(m, x, r, q, o.As<tp_mpc_solution>());
  };
  Run(solve, "mpc=NULL", Want::kNull,
      [&](Outs& o) { return call(o, nullptr, x0.data(), reference.data(), nullptr); });
  Run(solve, "x0=NULL", Want::kNull,
      [&](Outs& o) { return call(o, mpc, nullptr, reference.data(), nullptr); });
  Run(solve, "reference=NULL", Want::kNull,
      [&](Outs& o) { return call(o, mpc, x0.data(), nullptr, nullptr); });
  Run(solve, "out=NULL", Want::kNull,
      [&](Outs&) { return tp_mpc_solve(mpc, x0.data(), reference.data(), nullptr, nullptr); });
  SweepArray(solve, "x0", x0, kNonFinite, Want::kInvalid,
             [&](Outs& o, const double* x) { return call(o, mpc, x, reference.data(), nullptr); });
  SweepArray(solve, "x0", x0, kEdge, Want::kOk,
             [&](Outs& o, const double* x) { return call(o, mpc, x, reference.data(), nullptr); });
  for (std::size_t i : {std::size_t{0}, reference.size() - 1}) {
    for (double x : Join(kNonFinite, kEdge)) {
      std::vector<double> r = reference;
      r[i] = x;
      Run(solve, "reference[" + std::to_string(i) + "]=" + Fmt(x),
          std::isfinite(x) ? Want::kOk : Want::kInvalid,
          [&](Outs& o) { return call(o, mpc, x0.data(), r.data(), nullptr); });
      std::vector<double> q = other;
      q[i % q.size()] = x;
      Run(solve, "other_uav[" + std::to_string(i % q.size()) + "]=" + Fmt(x),
          std::isfinite(x) ? Want::kOk : Want::kInvalid,
          [&](Outs& o) { return call(o, mpc, x0.data(), reference.data(), q.data()); });
    }
  }
  Run("tp_mpc_reset", "mpc=NULL", Want::kNull, [](Outs&) { return tp_mpc_reset(nullptr); });
  Run("tp_mpc_reset", "mpc", Want::kOk, [&](Outs&) { return tp_mpc_reset(mpc); });
}

// The double fields of tp_fly_options with values each must reject.
std::vector<std::pair<std::string, std::vector<double>>> FlyInvalid() {
  const std::vector<double> any = Join(kNonFinite, kHuge);
  const std::vector<double> positive = Join(any, {0.0, -1.0, -1e-300, 1e-300});
  const std::vector<double> nonnegative = Join(any, {-1.0, -1e-300});
  return {{"v_max", positive},
          {"a_max", positive},
          {"tracking_margin", Join(nonnegative, {1.5})},
          {"physics_rate", Join(positive, {2e5})},
          {"control_rate", Join(positive, {19.0, 2e5})},
          {"publish_period", Join(positive, {0.0011})},
          {"log_rate", Join(positive, {2e5, 7.0})},
          {"position_noise", Join(nonnegative, {11.0})},
          {"wind[0]", Join(any, {2e3})},
          {"wind[2]", Join(any, {-2e3})},
          {"wind_gust", Join(nonnegative, {2e3})},
          {"command_delay", Join(nonnegative, {2e5})},
          {"hover_after", Join(nonnegative, {2e5})},
          {"rope_radius", Join(nonnegative, {1.5})},
          {"rope_linear_drag", Join(nonnegative, {2e3})},
          {"rope_quadratic_drag", Join(nonnegative, {2e3})},
          {"rope_compliance", Join(nonnegative, {1.5})},
          {"certify_speed_step", Join(any, {0.0, -1.0, 1.0, 1.5})}};
}

// The int fields of tp_fly_options (version 3) with values each must reject.
std::vector<std::pair<std::string, std::vector<int>>> FlyInvalidInts() {
  return {{"rope_model", {INT_MIN, -1, 2, INT_MAX}},
          {"plant_model", {INT_MIN, -1, 2, INT_MAX}},
          {"rope_nodes", {INT_MIN, 0, 2, 1001, INT_MAX}},
          {"rope_substeps", {INT_MIN, 0, 1001, INT_MAX}},
          {"rope_iterations", {INT_MIN, 0, 101, INT_MAX}},
          {"certify_max_rounds", {INT_MIN, -1, 51, INT_MAX}}};
}

int* FlyIntField(tp_fly_options* f, const std::string& name) {
  if (name == "rope_model") return &f->rope_model;
  if (name == "plant_model") return &f->plant_model;
  if (name == "rope_nodes") return &f->rope_nodes;
  if (name == "rope_substeps") return &f->rope_substeps;
  if (name == "rope_iterations") return &f->rope_iterations;
  if (name == "certify_max_rounds") return &f->certify_max_rounds;
  ADD_FAILURE() << name;
  return nullptr;
}

double* FlyField(tp_fly_options* f, const std::string& name) {
  if (name == "v_max") return &f->v_max;
  if (name == "a_max") return &f->a_max;
  if (name == "tracking_margin") return &f->tracking_margin;
  if (name == "physics_rate") return &f->physics_rate;
  if (name == "control_rate") return &f->control_rate;
  if (name == "publish_period") return &f->publish_period;
  if (name == "log_rate") return &f->log_rate;
  if (name == "position_noise") return &f->position_noise;
  if (name == "wind[0]") return &f->wind[0];
  if (name == "wind[2]") return &f->wind[2];
  if (name == "wind_gust") return &f->wind_gust;
  if (name == "command_delay") return &f->command_delay;
  if (name == "hover_after") return &f->hover_after;
  if (name == "rope_radius") return &f->rope_radius;
  if (name == "rope_linear_drag") return &f->rope_linear_drag;
  if (name == "rope_quadratic_drag") return &f->rope_quadratic_drag;
  if (name == "rope_compliance") return &f->rope_compliance;
  if (name == "certify_speed_step") return &f->certify_speed_step;
  ADD_FAILURE() << name;
  return nullptr;
}

void FlyOptions() {
  Run("tp_fly_options_init", "opts=NULL", Want::kNull,
      [](Outs&) { return tp_fly_options_init(nullptr, TP_FLY_OPTIONS_VERSION); });
  for (unsigned version : {0u, 4u, UINT_MAX}) {
    Run("tp_fly_options_init", "version=" + std::to_string(version), Want::kVersion,
        [version](Outs& o) { return tp_fly_options_init(o.As<tp_fly_options>(), version); });
  }
  Run("tp_scene_fly_options", "scene=NULL", Want::kNull, [](Outs& o) {
    o.As<tp_fly_options>()->version = TP_FLY_OPTIONS_VERSION;
    o.Ready();
    return tp_scene_fly_options(nullptr, o.As<tp_fly_options>());
  });
  Run("tp_scene_fly_options", "opts=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_fly_options(fixture_->scene, nullptr); });
  Run("tp_scene_fly_options", "version=garbage", Want::kVersion,
      [&](Outs& o) { return tp_scene_fly_options(fixture_->scene, o.As<tp_fly_options>()); });
  Run("tp_fly_options_default_disturbance", "opts=NULL", Want::kNull,
      [](Outs&) { return tp_fly_options_default_disturbance(nullptr); });
  Run("tp_fly_options_default_disturbance", "version=garbage", Want::kVersion,
      [](Outs& o) { return tp_fly_options_default_disturbance(o.As<tp_fly_options>()); });
}

void Fly() {
  const tp_scene* scene = fixture_->scene;
  const tp_path* path = fixture_->solved;
  const tp_fly_options base = QuickFly();
  const auto fly = [](Outs& o, const tp_scene* s, const tp_path* p, const tp_fly_options* f) {
    return tp_fly(s, p, f, o.Handle<tp_flight>(0, tp_flight_free));
  };
  Run("tp_fly", "scene=NULL", Want::kNull, [&](Outs& o) { return fly(o, nullptr, path, &base); });
  Run("tp_fly", "path=NULL", Want::kNull, [&](Outs& o) { return fly(o, scene, nullptr, &base); });
  Run("tp_fly", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_fly(scene, path, &base, nullptr); });
  Run("tp_fly", "unsolved path", Want::kInvalid,
      [&](Outs& o) { return fly(o, scene, fixture_->unsolved, &base); });
  const auto fly_plan = [&](Outs& o, const tp_scene* s, const tp_plan_options* p,
                            const tp_fly_options* f, bool out_path, bool out_flight) {
    return tp_fly_plan(s, p, f, out_path ? o.Handle<tp_path>(0, tp_path_free) : nullptr,
                       out_flight ? o.Handle<tp_flight>(1, tp_flight_free) : nullptr);
  };
  Run("tp_fly_plan", "scene=NULL", Want::kNull,
      [&](Outs& o) { return fly_plan(o, nullptr, nullptr, &base, true, true); });
  Run("tp_fly_plan", "out_path=NULL", Want::kNull,
      [&](Outs& o) { return fly_plan(o, scene, nullptr, &base, false, true); });
  Run("tp_fly_plan", "out_flight=NULL", Want::kNull,
      [&](Outs& o) { return fly_plan(o, scene, nullptr, &base, true, false); });
  tp_plan_options plan;
  tp_plan_options_init(&plan, TP_PLAN_OPTIONS_VERSION);
  plan.time_limit = -1;
  Run("tp_fly_plan", "plan_opts->time_limit=-1", Want::kInvalid,
      [&](Outs& o) { return fly_plan(o, scene, &plan, &base, true, true); });
  plan.time_limit = 1;
  plan.version = 0;
  Run("tp_fly_plan", "plan_opts->version=0", Want::kVersion,
      [&](Outs& o) { return fly_plan(o, scene, &plan, &base, true, true); });
  for (unsigned version : {0u, 4u}) {
    tp_fly_options f = base;
    f.version = version;
    Run("tp_fly", "opts->version=" + std::to_string(version), Want::kVersion,
        [&](Outs& o) { return fly(o, scene, path, &f); });
    Run("tp_fly_plan", "fly_opts->version=" + std::to_string(version), Want::kVersion,
        [&](Outs& o) { return fly_plan(o, scene, nullptr, &f, true, true); });
  }
  for (const auto& [name, values] : FlyInvalid()) {
    for (double x : values) {
      tp_fly_options f = base;
      *FlyField(&f, name) = x;
      Run("tp_fly", "opts->" + name + "=" + Fmt(x), Want::kInvalid,
          [&](Outs& o) { return fly(o, scene, path, &f); });
      Run("tp_fly_plan", "fly_opts->" + name + "=" + Fmt(x), Want::kInvalid,
          [&](Outs& o) { return fly_plan(o, scene, nullptr, &f, true, true); });
    }
  }
  for (const auto& [name, values] : FlyInvalidInts()) {
    SweepInts("tp_fly", "opts->" + name, values, Want::kInvalid, [&](Outs& o, int x) {
      tp_fly_options f = base;
      *FlyIntField(&f, name) = x;
      return fly(o, scene, path, &f);
    });
  }
}

// tp_flight_rope_*: the log readers' rows/columns protocol, NULLs, the rope.csv writer's I/O.
void RopeOutputs(const tp_flight* flight, const tp_flight* invalid) {
  Run("tp_flight_rope_summary_get", "flight=NULL", Want::kNull,
      [](Outs& o) { return tp_flight_rope_summary_get(nullptr, o.As<tp_flight_rope_summary>()); });
  Run("tp_flight_rope_summary_get", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_flight_rope_summary_get(flight, nullptr); });
  using Reader = int (*)(const tp_flight*, double*, size_t, size_t*, size_t*);
  for (const auto& [fn, read] :
       {std::pair<std::string, Reader>{"tp_flight_rope_log", tp_flight_rope_log},
        {"tp_flight_rope_nodes", tp_flight_rope_nodes}}) {
    const Reader r = read;
    Run(fn, "flight=NULL", Want::kNull,
        [&](Outs& o) { return r(nullptr, o.Doubles(), 10, o.Size(0), o.Size(1)); });
    for (size_t c : {size_t{0}, size_t{1}}) {
      Run(fn, "capacity_rows=" + std::to_string(c), Want::kTooSmall,
          [&](Outs& o) { return r(flight, o.Doubles(), c, o.Size(0), o.Size(1)); });
    }
    Run(fn, "sizes=NULL", Want::kTooSmall,
        [&](Outs& o) { return r(flight, o.Doubles(), 1, nullptr, nullptr); });
    Run(fn, "out=NULL", Want::kNull,
        [&](Outs& o) { return r(flight, nullptr, 100000, o.Size(0), o.Size(1)); });
    Run(fn, "invalid flight, no rows", Want::kOk,
        [&](Outs& o) { return r(invalid, nullptr, 0, o.Size(0), o.Size(1)); });
  }
  Run("tp_flight_certification_get", "flight=NULL", Want::kNull, [](Outs& o) {
    return tp_flight_certification_get(nullptr, o.As<tp_flight_certification>());
  });
  Run("tp_flight_certification_get", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_flight_certification_get(flight, nullptr); });
  Run("tp_flight_certification_get", "invalid flight", Want::kOk, [&](Outs& o) {
    return tp_flight_certification_get(invalid, o.As<tp_flight_certification>());
  });
  Run("tp_flight_certification_problem", "flight=NULL", Want::kNull,
      [](Outs& o) { return tp_flight_certification_problem(nullptr, o.Text(), 64, o.Size(0)); });
  Run("tp_flight_certification_problem", "text=NULL", Want::kNull,
      [&](Outs& o) { return tp_flight_certification_problem(invalid, nullptr, 4096, o.Size(0)); });
  for (size_t c : {size_t{0}, size_t{1}}) {  // the invalid flight was never flown: a problem
    Run("tp_flight_certification_problem", "invalid, capacity=" + std::to_string(c),
        Want::kTooSmall,
        [&](Outs& o) { return tp_flight_certification_problem(invalid, o.Text(), c, o.Size(0)); });
  }
  Run("tp_flight_write_rope_csv", "flight=NULL", Want::kNull,
      [](Outs&) { return tp_flight_write_rope_csv(nullptr, "/tmp/rope.csv"); });
  Run("tp_flight_write_rope_csv", "rope_csv=NULL", Want::kNull,
      [&](Outs&) { return tp_flight_write_rope_csv(flight, nullptr); });
  for (const char* file : {"", "/nonexistent/dir/rope.csv", "/"}) {
    Run("tp_flight_write_rope_csv", std::string("rope_csv=") + file, Want::kIo,
        [&](Outs&) { return tp_flight_write_rope_csv(flight, file); });
  }
}

void Flight() {
  const tp_flight* flight = fixture_->flight;
  Run("tp_flight_summary_get", "flight=NULL", Want::kNull,
      [](Outs& o) { return tp_flight_summary_get(nullptr, o.As<tp_flight_summary>()); });
  Run("tp_flight_summary_get", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_flight_summary_get(flight, nullptr); });
  Run("tp_flight_problem", "flight=NULL", Want::kNull,
      [](Outs& o) { return tp_flight_problem(nullptr, o.Text(), 64, o.Size(0)); });
  Run("tp_flight_problem", "text=NULL", Want::kNull,
      [&](Outs& o) { return tp_flight_problem(flight, nullptr, 64, o.Size(0)); });
  Run("tp_flight_problem", "capacity=0", Want::kTooSmall,
      [&](Outs& o) { return tp_flight_problem(flight, o.Text(), 0, o.Size(0)); });
  Run("tp_flight_problem", "capacity=1", Want::kOk,  // valid: the problem is ""
      [&](Outs& o) { return tp_flight_problem(flight, o.Text(), 1, nullptr); });
  const tp_flight* invalid = fixture_->invalid_flight;
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run("tp_flight_problem", "invalid, capacity=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return tp_flight_problem(invalid, o.Text(), c, o.Size(0)); });
  }
  Run("tp_flight_trajectory", "invalid flight", Want::kInvalid, [&](Outs& o) {
    return tp_flight_trajectory(invalid, 1, o.Handle<tp_trajectory>(0, tp_trajectory_free));
  });
  Run("tp_flight_write_csv", "invalid flight, trajectory_csv", Want::kInvalid,
      [&](Outs&) { return tp_flight_write_csv(invalid, nullptr, "/tmp/never_written.csv"); });
  const auto trajectory = [](Outs& o, const tp_flight* f, int uav) {
    return tp_flight_trajectory(f, uav, o.Handle<tp_trajectory>(0, tp_trajectory_free));
  };
  Run("tp_flight_trajectory", "flight=NULL", Want::kNull,
      [&](Outs& o) { return trajectory(o, nullptr, 1); });
  Run("tp_flight_trajectory", "out=NULL", Want::kNull,
      [&](Outs&) { return tp_flight_trajectory(flight, 1, nullptr); });
  SweepInts("tp_flight_trajectory", "uav", {INT_MIN, -1, 0, 3, INT_MAX}, Want::kInvalid,
            [&](Outs& o, int uav) { return trajectory(o, flight, uav); });
  const auto log = [](Outs& o, const tp_flight* f, double* out, size_t capacity) {
    return tp_flight_log(f, out, capacity, o.Size(0), o.Size(1));
  };
  Run("tp_flight_log", "flight=NULL", Want::kNull,
      [&](Outs& o) { return log(o, nullptr, o.Doubles(), 10); });
  for (size_t c : {size_t{0}, size_t{1}}) {
    Run("tp_flight_log", "capacity_rows=" + std::to_string(c), Want::kTooSmall,
        [&](Outs& o) { return log(o, flight, o.Doubles(), c); });
  }
  Run("tp_flight_log", "sizes=NULL", Want::kTooSmall,
      [&](Outs& o) { return tp_flight_log(flight, o.Doubles(), 1, nullptr, nullptr); });
  Run("tp_flight_log", "out=NULL", Want::kNull,
      [&](Outs& o) { return log(o, flight, nullptr, 100000); });
  Run("tp_flight_log", "invalid flight, no rows", Want::kOk,
      [&](Outs& o) { return log(o, invalid, nullptr, 0); });
  RopeOutputs(flight, invalid);
  Run("tp_flight_write_csv", "flight=NULL", Want::kNull,
      [](Outs&) { return tp_flight_write_csv(nullptr, "/tmp/a.csv", nullptr); });
  Run("tp_flight_write_csv", "both NULL", Want::kOk,
      [&](Outs&) { return tp_flight_write_csv(flight, nullptr, nullptr); });
  for (const char* file : {"", "/nonexistent/dir/sim.csv", "/"}) {
    Run("tp_flight_write_csv", std::string("sim_csv=") + file, Want::kIo,
        [&](Outs&) { return tp_flight_write_csv(flight, file, nullptr); });
    Run("tp_flight_write_csv", std::string("trajectory_csv=") + file, Want::kIo,
        [&](Outs&) { return tp_flight_write_csv(flight, nullptr, file); });
  }
}

// A tp_cancel that frees itself.
struct Token {
  Token() { tp_cancel_create(&token); }
  ~Token() { tp_cancel_free(token); }
  tp_cancel* token = nullptr;
};

void Cancel() {
  Run("tp_cancel_create", "out=NULL", Want::kNull, [](Outs&) { return tp_cancel_create(nullptr); });
  Run("tp_cancel_create", "valid", Want::kOk,
      [](Outs& o) { return tp_cancel_create(o.Handle<tp_cancel>(0, tp_cancel_free)); });
  Run("tp_cancel_request", "cancel=NULL", Want::kNull,
      [](Outs&) { return tp_cancel_request(nullptr); });
  Run("tp_cancel_reset", "cancel=NULL", Want::kNull,
      [](Outs&) { return tp_cancel_reset(nullptr); });
  const Token requested;
  ASSERT_NE(requested.token, nullptr);
  Run("tp_cancel_reset", "valid", Want::kOk,
      [&](Outs&) { return tp_cancel_reset(requested.token); });
  Run("tp_cancel_request", "valid", Want::kOk,
      [&](Outs&) { return tp_cancel_request(requested.token); });
  // A requested token: every call that takes one fails with its outputs NULL.
  const tp_scene* scene = fixture_->scene;
  tp_plan_options plan;
  tp_scene_plan_options(scene, (plan.version = TP_PLAN_OPTIONS_VERSION, &plan));
  plan.cancel = requested.token;
  Run("tp_plan", "cancel requested", Want::kCancelled,
      [&](Outs& o) { return tp_plan(scene, &plan, o.Handle<tp_path>(0, tp_path_free)); });
  Run("tp_plan_with_budget", "cancel requested", Want::kCancelled, [&](Outs& o) {
    return tp_plan_with_budget(scene, &plan, 1000000, o.Handle<tp_path>(0, tp_path_free));
  });
  tp_fly_options fly = QuickFly();
  fly.cancel = requested.token;
  Run("tp_fly", "cancel requested", Want::kCancelled, [&](Outs& o) {
    return tp_fly(scene, fixture_->solved, &fly, o.Handle<tp_flight>(0, tp_flight_free));
  });
  const auto fly_plan = [&](Outs& o, const tp_plan_options* p, const tp_fly_options* f) {
    return tp_fly_plan(scene, p, f, o.Handle<tp_path>(0, tp_path_free),
                       o.Handle<tp_flight>(1, tp_flight_free));
  };
  Run("tp_fly_plan", "fly_opts->cancel requested", Want::kCancelled,
      [&](Outs& o) { return fly_plan(o, nullptr, &fly); });
  Run("tp_fly_plan", "plan_opts->cancel requested", Want::kCancelled,
      [&](Outs& o) { return fly_plan(o, &plan, nullptr); });
  const Token other;
  tp_fly_options fly_other = fly;
  fly_other.cancel = other.token;
  Run("tp_fly_plan", "two different tokens", Want::kInvalid,
      [&](Outs& o) { return fly_plan(o, &plan, &fly_other); });
  // Version 1 (without `cancel`) is still read, and its init writes none of version 2's field.
  tp_plan_options plan1 = plan;
  plan1.version = 1;  // the requested token is then not read
  Run("tp_plan_with_budget", "version 1 ignores cancel", Want::kOk, [&](Outs& o) {
    return tp_plan_with_budget(scene, &plan1, 2000, o.Handle<tp_path>(0, tp_path_free));
  });
  Run("tp_plan_options_init", "version 1 writes no cancel", Want::kOk, [](Outs& o) {
    const int status = tp_plan_options_init(o.As<tp_plan_options>(), 1);
    EXPECT_EQ(*o.As<unsigned char>(offsetof(tp_plan_options, cancel)), 0xA5);
    return status;
  });
  Run("tp_plan_options_init", "version 2 writes no threads", Want::kOk, [](Outs& o) {
    const int status = tp_plan_options_init(o.As<tp_plan_options>(), 2);
    EXPECT_EQ(*o.As<unsigned char>(offsetof(tp_plan_options, threads)), 0xA5);
    return status;
  });
  Run("tp_load_options_init", "version 1 writes no checker", Want::kOk, [](Outs& o) {
    const int status = tp_load_options_init(o.As<tp_load_options>(), 1);
    EXPECT_EQ(*o.As<unsigned char>(offsetof(tp_load_options, checker)), 0xA5);
    return status;
  });
  Run("tp_fly_options_init", "version 1 writes no cancel", Want::kOk, [](Outs& o) {
    const int status = tp_fly_options_init(o.As<tp_fly_options>(), 1);
    EXPECT_EQ(*o.As<unsigned char>(offsetof(tp_fly_options, cancel)), 0xA5);
    return status;
  });
}

void StructLayout() {
  const std::string fn = "tp_struct_layout";
  const auto call = [](Outs& o, const char* s, const char* f) {
    return tp_struct_layout(s, f, o.Size(0), o.As<size_t>());
  };
  Run(fn, "struct_name=NULL", Want::kNull, [&](Outs& o) { return call(o, nullptr, nullptr); });
  Run(fn, "out_size=NULL", Want::kNull,
      [](Outs& o) { return tp_struct_layout("tp_catenary", nullptr, nullptr, o.As<size_t>()); });
  Run(fn, "out_offset=NULL", Want::kNull,
      [](Outs& o) { return tp_struct_layout("tp_catenary", nullptr, o.Size(0), nullptr); });
  for (const char* s : {"", "tp_nope", "TP_CATENARY", "tp_catenary "}) {
    Run(fn, std::string("struct_name=") + s, Want::kInvalid,
        [&](Outs& o) { return call(o, s, nullptr); });
  }
  for (const char* f : {"", "nope", "A", "a "}) {
    Run(fn, std::string("field_name=") + f, Want::kInvalid,
        [&](Outs& o) { return call(o, "tp_catenary", f); });
  }
}

// ---- load options (tp_load_options) ----------------------------------------------------------

void LoadOptions() {
  const std::string init = "tp_load_options_init";
  Run(init, "opts=NULL", Want::kNull,
      [](Outs&) { return tp_load_options_init(nullptr, TP_LOAD_OPTIONS_VERSION); });
  for (unsigned version : {0u, 3u, UINT_MAX}) {
    Run(init, "version=" + std::to_string(version), Want::kVersion,
        [version](Outs& o) { return tp_load_options_init(o.As<tp_load_options>(), version); });
  }
  Run(init, "ok", Want::kOk, [](Outs& o) {
    return tp_load_options_init(o.As<tp_load_options>(), TP_LOAD_OPTIONS_VERSION);
  });

  const std::string fn = "tp_scene_load_with_options";
  const std::string& file = fixture_->scenario_file;
  tp_load_options defaults;
  tp_load_options_init(&defaults, TP_LOAD_OPTIONS_VERSION);
  const auto load = [&](Outs& o, const char* path, const tp_load_options* opts) {
    return tp_scene_load_with_options(o.Handle<tp_scene>(0, tp_scene_free), path, opts);
  };
  Run(fn, "out=NULL", Want::kNull,
      [&](Outs&) { return tp_scene_load_with_options(nullptr, file.c_str(), &defaults); });
  Run(fn, "path=NULL", Want::kNull, [&](Outs& o) { return load(o, nullptr, &defaults); });
  Run(fn, "opts=NULL", Want::kOk, [&](Outs& o) { return load(o, file.c_str(), nullptr); });
  for (unsigned version : {0u, 3u, UINT_MAX}) {
    tp_load_options opts = defaults;
    opts.version = version;
    Run(fn, "version=" + std::to_string(version), Want::kVersion,
        [&](Outs& o) { return load(o, file.c_str(), &opts); });
  }
  for (const std::string& path : {std::string(""), std::string("/nonexistent/x.yaml"),
                                  Repo() + "scenarios/tunnel/", Repo() + "capi/tetherplan.h"}) {
    Run(fn, "path=" + path, Want::kError,
        [&](Outs& o) { return load(o, path.c_str(), &defaults); });
  }
  // Each cap at 0 refuses the tunnel; at the top of its type it loads.
  const std::pair<const char*, void (*)(tp_load_options*, bool)> caps[] = {
      {"max_file_bytes",
       [](tp_load_options* x, bool top) { x->max_file_bytes = top ? UINT64_MAX : 0; }},
      {"max_obstacles",
       [](tp_load_options* x, bool top) { x->max_obstacles = top ? SIZE_MAX : 0; }},
      {"max_scene_triangles",
       [](tp_load_options* x, bool top) { x->max_scene_triangles = top ? SIZE_MAX : 0; }},
      {"max_mesh_file_bytes",
       [](tp_load_options* x, bool top) { x->max_mesh_file_bytes = top ? UINT64_MAX : 0; }},
  };
  for (const auto& [name, set] : caps) {
    for (bool top : {false, true}) {
      tp_load_options opts = defaults;
      set(&opts, top);
      Run(fn, std::string(name) + (top ? "=max" : "=0"), top ? Want::kOk : Want::kInvalid,
          [&](Outs& o) { return load(o, file.c_str(), &opts); });
    }
  }
}

// ---- overrides (tp_scene_load_with_overrides) -------------------------------------------------

void LoadOverrides() {
  const std::string fn = "tp_scene_load_with_overrides";
  const std::string& file = fixture_->scenario_file;
  const auto load = [&](Outs& o, const char* path, const tp_load_options* opts,
                        std::vector<const char*> keys, std::vector<const char*> values) {
    return tp_scene_load_with_overrides(o.Handle<tp_scene>(0, tp_scene_free), path, opts,
                                        keys.data(), values.data(), keys.size());
  };
  const char* one_key[] = {"rope_length"};
  const char* one_value[] = {"1.5"};
  Run(fn, "out=NULL", Want::kNull, [&](Outs&) {
    return tp_scene_load_with_overrides(nullptr, file.c_str(), nullptr, one_key, one_value, 1);
  });
  Run(fn, "path=NULL", Want::kNull, [&](Outs& o) { return load(o, nullptr, nullptr, {}, {}); });
  Run(fn, "count=0,keys=NULL", Want::kOk, [&](Outs& o) {
    return tp_scene_load_with_overrides(o.Handle<tp_scene>(0, tp_scene_free), file.c_str(), nullptr,
                                        nullptr, nullptr, 0);
  });
  Run(fn, "keys=NULL", Want::kNull, [&](Outs& o) {
    return tp_scene_load_with_overrides(o.Handle<tp_scene>(0, tp_scene_free), file.c_str(), nullptr,
                                        nullptr, one_value, 1);
  });
  Run(fn, "values=NULL", Want::kNull, [&](Outs& o) {
    return tp_scene_load_with_overrides(o.Handle<tp_scene>(0, tp_scene_free), file.c_str(), nullptr,
                                        one_key, nullptr, 1);
  });
  Run(fn, "keys[0]=NULL", Want::kNull,
      [&](Outs& o) { return load(o, file.c_str(), nullptr, {nullptr}, {"1"}); });
  Run(fn, "values[0]=NULL", Want::kNull,
      [&](Outs& o) { return load(o, file.c_str(), nullptr, {"rope_length"}, {nullptr}); });
  tp_load_options opts;
  tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION);
  opts.version = 0;
  Run(fn, "version=0", Want::kVersion,
      [&](Outs& o) { return load(o, file.c_str(), &opts, {}, {}); });
  opts.version = TP_LOAD_OPTIONS_VERSION;
  Run(fn, "ok", Want::kOk,
      [&](Outs& o) { return load(o, file.c_str(), &opts, {"rope_length"}, {"1.5"}); });
  Run(fn, "path=/nonexistent", Want::kIo,
      [&](Outs& o) { return load(o, "/nonexistent/x.yaml", nullptr, {}, {}); });
  const std::pair<const char*, const char*> bad[] = {
      {"nope", "1"},       {"rope_length", "-1"},  {"rope_length", "x"},
      {"", "1"},           {"body..x", "1"},       {"distance[9]", "1"},
      {"distance", "[1,"}, {"rope_length", "0.5"}, {"rope_length.x", "1"}};
  for (const auto& [key, value] : bad) {
    Run(fn, std::string("override ") + key + "=" + value, Want::kError,
        [&](Outs& o) { return load(o, file.c_str(), nullptr, {key}, {value}); });
  }
}

// ---- obstacle files (tp_scene_obstacle_file) ---------------------------------------------------

void ObstacleFile() {
  const std::string fn = "tp_scene_obstacle_file";
  const tp_scene* scene = fixture_->scene;
  Run(fn, "scene=NULL", Want::kNull,
      [](Outs& o) { return tp_scene_obstacle_file(nullptr, 0, o.Text(), 4096, o.Size(0)); });
  Run(fn, "path=NULL", Want::kNull,
      [&](Outs& o) { return tp_scene_obstacle_file(scene, 0, nullptr, 4096, o.Size(0)); });
  Run(fn, "required=NULL", Want::kOk,
      [&](Outs& o) { return tp_scene_obstacle_file(scene, 1, o.Text(), 4096, nullptr); });
  for (size_t capacity : {size_t{0}, size_t{1}}) {
    Run(fn, "capacity=" + std::to_string(capacity), Want::kTooSmall,
        [&](Outs& o) { return tp_scene_obstacle_file(scene, 0, o.Text(), capacity, o.Size(0)); });
  }
  Run(fn, "capacity=0,path=NULL", Want::kTooSmall,
      [&](Outs& o) { return tp_scene_obstacle_file(scene, 0, nullptr, 0, o.Size(0)); });
  for (size_t index : {size_t{2}, size_t{99}, SIZE_MAX}) {
    Run(fn, "index=" + std::to_string(index), Want::kInvalid,
        [&](Outs& o) { return tp_scene_obstacle_file(scene, index, o.Text(), 4096, o.Size(0)); });
  }
}

// ---- coverage: every exported function has cases ---------------------------------------------

// The TP_API functions capi/tetherplan.h declares.
std::set<std::string> DeclaredFunctions() {
  std::ifstream in(Repo() + "capi/tetherplan.h");
  std::stringstream text;
  text << in.rdbuf();
  const std::string header = text.str();
  const std::regex declaration(R"(TP_API[^;(]*?\b(tp_\w+)\s*\()");
  std::set<std::string> names;
  for (auto it = std::sregex_iterator(header.begin(), header.end(), declaration);
       it != std::sregex_iterator(); ++it) {
    names.insert((*it)[1]);
  }
  return names;
}

// The tp_ symbols libtetherplan.so exports (nm -D), empty if nm cannot be run.
std::set<std::string> ExportedFunctions() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&tp_version), &info) == 0 || info.dli_fname == nullptr) {
    return {};
  }
  const std::string command =
      std::string("nm -D --defined-only '") + info.dli_fname + "' 2>/dev/null";
  std::set<std::string> names;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return names;
  char line[512];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    std::istringstream fields(line);
    std::string address, type, name;
    if (fields >> address >> type >> name && type == "T" && name.rfind("tp_", 0) == 0) {
      names.insert(name);
    }
  }
  pclose(pipe);
  return names;
}

// Checks that every exported function had cases.
void CoversEveryExport() {
  const std::set<std::string> declared = DeclaredFunctions();
  ASSERT_GT(declared.size(), 50u);
  const std::set<std::string> exported = ExportedFunctions();
  if (!exported.empty()) {
    EXPECT_EQ(exported, declared) << "header and exports disagree";
  }
  std::set<std::string> all = declared;
  all.insert(exported.begin(), exported.end());
  for (const std::string& fn : all) EXPECT_TRUE(g_covered.count(fn) == 1) << fn << " has no cases";
  for (const std::string& fn : g_covered)
    EXPECT_TRUE(all.count(fn) == 1) << fn << " is not exported";
  std::printf("bad-input matrix: %d calls over %zu functions (%zu exported)\n", g_calls,
              g_covered.size(), exported.size());
}

}  // namespace

// One test, so that the coverage check sees every call (ctest runs each gtest test apart).
TEST(CapiBadInput, EveryExportedFunction) {
  std::unique_ptr<Fixture> fixture = MakeFixture();
  ASSERT_NE(fixture, nullptr) << "fixture: " << tp_last_error();
  fixture_ = fixture.get();
  const std::pair<const char*, void (*)()> groups[] = {
      {"VersionAndStrings", VersionAndStrings},
      {"FreeNullIsANoOp", FreeNullIsANoOp},
      {"Rope", Rope},
      {"Formation", Formation},
      {"Body", Body},
      {"SceneLoad", SceneLoad},
      {"LoadOverrides", LoadOverrides},
      {"SceneQueries", SceneQueries},
      {"Planning", Planning},
      {"Paths", Paths},
      {"Trajectories", Trajectories},
      {"Sync", Sync},
      {"Mpc", Mpc},
      {"FlyOptions", FlyOptions},
      {"Fly", Fly},
      {"Flight", Flight},
      {"Cancel", Cancel},
      {"StructLayout", StructLayout},
      {"LoadOptions", LoadOptions},
      {"ObstacleFile", ObstacleFile},
  };
  for (const auto& [name, group] : groups) {
    SCOPED_TRACE(name);
    group();
  }
  CoversEveryExport();
  fixture_ = nullptr;
}
