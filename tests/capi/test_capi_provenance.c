/* Tests of tp_path_provenance_get from C99: a planned path keeps the options it was planned with
 * (also when its endpoints were invalid), a path from given waypoints knows only its motion
 * resolution, and the path JSON records the same under "provenance" with the library version
 * and the units. The scenarios directory is argv[1], else $TETHERPLAN_SCENARIOS, else derived
 * from __FILE__. Prints "N passed, M failed" and returns non-zero on any failure. */

#include "tetherplan.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

static char g_dir[4000];
static char g_tunnel[4096];

/* The whole text of a file into out[capacity] (NUL-terminated); 0 if unreadable. */
static int read_text(const char* path, char* out, size_t capacity) {
  FILE* f = fopen(path, "rb");
  size_t n;
  if (f == NULL) return 0;
  n = fread(out, 1, capacity - 1, f);
  fclose(f);
  out[n] = '\0';
  return 1;
}

/* The path JSON of `path` contains every one of the NULL-terminated `pieces`. */
static int json_contains(const tp_path* path, const char* const* pieces) {
  static char text[1 << 16];
  const char* file = "/tmp/tetherplan_test_capi_provenance.json";
  int ok = tp_path_save_json(path, file) == TP_OK && read_text(file, text, sizeof text);
  remove(file);
  for (; ok && *pieces != NULL; ++pieces) {
    if (strstr(text, *pieces) == NULL) {
      fprintf(stderr, "path JSON lacks %s\n", *pieces);
      ok = 0;
    }
  }
  return ok;
}

static tp_path_provenance provenance_of(const tp_path* path) {
  tp_path_provenance p;
  memset(&p, 0xab, sizeof p);
  p.version = TP_PATH_PROVENANCE_VERSION;
  CHECK(tp_path_provenance_get(path, &p) == TP_OK);
  return p;
}

/* Planned with explicit options: every one of them comes back, and the JSON says the same. */
static void test_planned(const tp_scene* scene, tp_path** out_planned) {
  tp_plan_options opts;
  tp_path* path = NULL;
  tp_path_provenance p;
  char version[64];
  const char* pieces[] = {"\"provenance\": {\"library_version\": \"",
                          version,
                          "\"origin\": \"planned\"",
                          "\"planner\": \"rrtconnect\"",
                          "\"seed\": 7",
                          "\"time_limit_s\": 60",
                          "\"simplify\": false",
                          "\"simplify_time_s\": 0.5",
                          "\"max_checks\": 100000",
                          "\"motion_resolution_m\": 0.02",
                          "\"units\": {\"length\": \"m\", \"angle\": \"rad\", \"time\": \"s\"",
                          "\"formation_columns\": [\"x\", \"y\", \"z\", \"yaw\", \"d\", \"theta\"]",
                          "\"scenario\": \"tunnel\"",
                          NULL};
  snprintf(version, sizeof version, "\"%s\"", tp_version());
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_plan_options(scene, &opts) == TP_OK);
  opts.algorithm = "rrtconnect";
  opts.seed = 7;
  opts.time_limit = 60;
  opts.simplify = 0;
  opts.simplify_time = 0.5;
  opts.motion_resolution = 0.02;
  CHECK(tp_plan_with_budget(scene, &opts, 100000, &path) == TP_OK && path != NULL);
  *out_planned = path;
  if (path == NULL) return;
  p = provenance_of(path);
  CHECK(p.version == TP_PATH_PROVENANCE_VERSION && p.planned == 1);
  CHECK(p.algorithm != NULL && strcmp(p.algorithm, "rrtconnect") == 0);
  CHECK(p.seed == 7 && p.time_limit == 60 && p.simplify == 0 && p.simplify_time == 0.5);
  CHECK(p.max_checks == 100000 && p.motion_resolution == 0.02);
  CHECK(json_contains(path, pieces));
}

/* Without options: the scenario's settings; with invalid endpoints: still what was asked. */
static void test_scenario_settings_and_invalid_start(const tp_scene* scene) {
  tp_plan_options opts;
  tp_path* path = NULL;
  tp_path_provenance p;
  int status = -1;
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_plan_options(scene, &opts) == TP_OK); /* start and goal: the scenario's */
  opts.override_endpoints = 1;
  opts.start[0] = 100; /* out of bounds */
  opts.seed = 11;
  CHECK(tp_plan(scene, &opts, &path) == TP_OK && path != NULL);
  if (path == NULL) return;
  CHECK(tp_path_outcome(path, &status, NULL) == TP_OK && status == TP_PLAN_INVALID_START);
  p = provenance_of(path);
  CHECK(p.planned == 1 && p.seed == 11 && strcmp(p.algorithm, opts.algorithm) == 0);
  CHECK(p.time_limit == opts.time_limit && p.motion_resolution == opts.motion_resolution);
  CHECK(p.simplify == opts.simplify && p.simplify_time == opts.simplify_time);
  CHECK(p.max_checks == 0);
  tp_path_free(path);
}

/* From given waypoints: only the resolution is known, the JSON says null for the rest. */
static void test_given_waypoints(const tp_scene* scene, const tp_path* planned) {
  size_t count = 0;
  double* formation;
  tp_path* path = NULL;
  tp_path_provenance p;
  const char* pieces[] = {"\"origin\": \"given_waypoints\"",
                          "\"planner\": null",
                          "\"seed\": null",
                          "\"time_limit_s\": null",
                          "\"simplify\": null",
                          "\"simplify_time_s\": null",
                          "\"max_checks\": null",
                          "\"motion_resolution_m\": 0.0625",
                          NULL};
  CHECK(tp_path_formation(planned, NULL, 0, &count) == TP_ERR_BUFFER_TOO_SMALL && count >= 2);
  formation = (double*)malloc(sizeof(double) * 6 * count);
  if (formation == NULL) return;
  CHECK(tp_path_formation(planned, formation, count, NULL) == TP_OK);
  CHECK(tp_path_from_formation(scene, formation, count, 0.0625, &path) == TP_OK && path != NULL);
  free(formation);
  if (path == NULL) return;
  p = provenance_of(path);
  CHECK(p.planned == 0 && p.algorithm == NULL && p.seed == 0 && p.time_limit == 0);
  CHECK(p.simplify == 0 && p.simplify_time == 0 && p.max_checks == 0);
  CHECK(p.motion_resolution == 0.0625);
  CHECK(json_contains(path, pieces));
  tp_path_free(path);
}

/* Errors name the function and the problem, and write nothing. */
static void test_errors(const tp_path* path) {
  tp_path_provenance p, before;
  memset(&p, 0xab, sizeof p);
  p.version = TP_PATH_PROVENANCE_VERSION + 1;
  before = p;
  CHECK_ERROR(tp_path_provenance_get(path, &p), TP_ERR_VERSION, "tp_path_provenance_get",
              "tp_path_provenance", NULL);
  CHECK(memcmp(&p, &before, sizeof p) == 0);
  p.version = TP_PATH_PROVENANCE_VERSION;
  CHECK_ERROR(tp_path_provenance_get(NULL, &p), TP_ERR_NULL_POINTER, "tp_path_provenance_get",
              "path", NULL);
  CHECK_ERROR(tp_path_provenance_get(path, NULL), TP_ERR_NULL_POINTER, "tp_path_provenance_get",
              "out", NULL);
}

int main(int argc, char** argv) {
  tp_scene* scene = NULL;
  tp_path* planned = NULL;
  find_scenario_dir(argc, argv, g_dir, sizeof g_dir);
  snprintf(g_tunnel, sizeof g_tunnel, "%s/tunnel/scenario.yaml", g_dir);
  CHECK(tp_scene_load(&scene, g_tunnel) == TP_OK && scene != NULL);
  if (scene == NULL) {
    fprintf(stderr, "cannot load %s: %s\n", g_tunnel, tp_last_error());
    return check_report();
  }
  test_planned(scene, &planned);
  test_scenario_settings_and_invalid_start(scene);
  if (planned != NULL) {
    int status = -1;
    CHECK(tp_path_outcome(planned, &status, NULL) == TP_OK && status == TP_PLAN_SOLVED);
    if (status == TP_PLAN_SOLVED) test_given_waypoints(scene, planned);
    test_errors(planned);
  }
  tp_path_free(planned);
  tp_scene_free(scene);
  return check_report();
}
