// libFuzzer target: bytes as a scenario YAML document. ParseScenario reads it as if it were
// scenarios/tunnel/scenario.yaml (so that the shipped meshes resolve); when it loads, the scene
// is built and the start and goal are checked. Bad input may only get a ScenarioError or a
// std::invalid_argument (see fuzz_support.h); a crash, a sanitizer report, a hang (-timeout) or
// any other exception is a finding. Seeds: scenarios/*/scenario.yaml (scripts/fuzz.sh).

#include "core/world/scenario.h"
#include "core/world/scene.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

// Smaller than the defaults, so that one input stays fast: a hostile count of obstacles or
// triangles is rejected by the same cap either way.
tetherplan::LoadLimits FuzzLimits() {
  tetherplan::LoadLimits limits;
  limits.max_file_bytes = 1 << 16;
  limits.max_obstacles = 64;
  limits.max_scene_triangles = 100'000;
  limits.max_mesh_file_bytes = 1 << 20;
  return limits;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tetherplan;
  static const LoadLimits limits = FuzzLimits();
  static const std::string source = TETHERPLAN_SOURCE_DIR "/scenarios/tunnel/scenario.yaml";
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario scenario;
  if (!fuzz::ExpectOnlyInputErrors("ParseScenario",
                                   [&] { scenario = ParseScenario(text, source, limits); })) {
    return 0;
  }
  // What loads once validates again: the scene validates the scenario it is given.
  fuzz::ExpectOnlyInputErrors("Scene", [&] {
    const Scene scene(scenario, limits);
    CollisionScratch scratch(scene);
    for (const FormationState& state : {scenario.start, scenario.goal}) {
      const StateRule rule = scene.Check(state, &scratch);
      // The verdict is a function of the state: the same query answers the same.
      if (scene.Check(state, &scratch) != rule) {
        std::fprintf(stderr, "FINDING: Scene::Check answered twice differently\n");
        std::abort();
      }
    }
  });
  return 0;
}
