// What the static-rope assumption costs (issue 10, item 6): every shipped scenario flown with
// the dynamic rope (N = 20) and the scenario's plant at several cruise speeds, once as planned
// and once certified by FlyPath's repair, as a Markdown table.
//   build/bench_rope_study [OUTPUT.md]   (stdout without OUTPUT.md)
// Scenario directory: scenarios/ of the repository, or TETHERPLAN_SCENARIO_DIR. Deterministic:
// RRT seed 1 with a check budget instead of a clock, fixed simulation seeds.

#include "core/execution/fly.h"
#include "core/planning/formation_planner.h"
#include "core/util/atomic_file.h"
#include "core/world/scene.h"

#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

const char* const kScenarios[] = {"tunnel", "inclined_hole", "yaw_slot", "sag_gap",
                                  "corridor_turn"};
const double kSpeeds_mps[] = {0.5, 1.0, 2.0, 3.0};

std::string ScenarioPath(const std::string& name) {
  const char* dir = std::getenv("TETHERPLAN_SCENARIO_DIR");
  const std::string file = __FILE__;
  const std::string root = dir ? dir : file.substr(0, file.rfind("bench/")) + "scenarios";
  return root + "/" + name + "/scenario.yaml";
}

// The path as the tests plan it: RRT, seed 1, clock-free, in the scene grown by the margin.
std::vector<FormationState> PlanPath(const Scene& scene, const FlyOptions& options) {
  PlanRequest request = RequestFromScenario(scene.scenario());
  request.algorithm = "rrt";
  request.seed = 1;
  request.time_limit_s = 3600;
  request.simplify_time_s = 3600;
  request.max_checks = 200000;
  const PlanResult r = PlanFormationPath(*scene.WithMargin(options.tracking_margin_m), request);
  if (r.status != PlanStatus::kSolved) return {};
  return r.formation;
}

std::string Mm(double m) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << 1e3 * m;
  return out.str();
}

// "no (0.0)" / "**yes**: 1.5 mm, 23 samples".
std::string LeftBody(const RopeSummary& rope) {
  if (!rope.left_body()) return "no";
  return "**yes**: " + Mm(rope.outside_body_max_m) + " mm, " +
         std::to_string(rope.outside_body_samples) + " samples";
}

int Collisions(const SimSummary& s) {
  return s.collisions + s.rope.rope_collisions + s.rope.uav_collisions;
}

// One table row: the flight as planned at v_max, then the certified one.
std::string Row(const std::string& name, double v_max, const FlyResult& plain,
                const FlyResult& repaired) {
  std::ostringstream row;
  row << "| " << name << " | " << v_max << " | ";
  if (!plain.flight_plan.valid) {
    row << "not flown: " << plain.flight_plan.problem << " | | | | | | | |";
    return row.str();
  }
  const SimSummary& s = plain.sim.summary;
  row << Mm(s.rope.deviation_max_m) << " | " << Mm(s.rope.clearance_min_m) << " | "
      << LeftBody(s.rope) << " | " << Collisions(s) << " | " << Mm(s.position_error_rms_overall_m)
      << " | " << std::setprecision(3) << s.flight_time_s << " | ";
  const RopeCertification& c = repaired.certification;
  if (c.certified) {
    row << "yes | " << std::setprecision(3) << c.speed_factor << " (" << c.rounds
        << (c.rounds == 1 ? " round" : " rounds") << ", " << std::setprecision(3)
        << repaired.sim.summary.flight_time_s << " s) |";
  } else {
    row << "**no**: " << c.problem << " | |";
  }
  return row.str();
}

int Run(int argc, char** argv) {
  std::ostringstream table;
  table << "| scenario | v_max (m/s) | deviation from catenary (mm) | rope clearance (mm) | "
           "left the certified body | collisions | RMS tracking (mm) | flight time (s) | "
           "certified by repair | "
           "speed factor (rounds, flight time) |\n"
        << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const char* name : kScenarios) {
    const std::shared_ptr<const Scene> scene = Scene::Load(ScenarioPath(name));
    FlyOptions options = FlyOptionsFromScenario(scene->scenario());
    options.sim.rope_model = RopeModel::kDynamic;
    options.sim.plant_model = PlantModel::kScenario;
    const std::vector<FormationState> path = PlanPath(*scene, options);
    if (path.empty()) {
      table << "| " << name << " | | path not solved | | | | | | | |\n";
      continue;
    }
    for (const double v_max : kSpeeds_mps) {
      options.limits.v_max_mps = v_max;
      FlyOptions plain_options = options;
      plain_options.certification.repair = false;
      const FlyResult plain = FlyPath(*scene, path, plain_options);
      const FlyResult repaired = FlyPath(*scene, path, options);
      table << Row(name, v_max, plain, repaired) << "\n";
      std::cerr << name << " v_max " << v_max << " done\n";
    }
  }
  if (argc > 1) {
    const std::string text = table.str();
    WriteFileAtomically(argv[1], [&text](std::ostream& out) { out << text; });
  } else {
    std::cout << table.str();
  }
  return 0;
}

}  // namespace
}  // namespace tetherplan

int main(int argc, char** argv) {
  try {
    return tetherplan::Run(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "bench_rope_study: " << error.what() << "\n";
    return 1;
  }
}
