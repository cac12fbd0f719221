/* Tests of the flight pipeline through the C ABI from C99: tp_fly_plan (plan in the scene grown
 * by the tracking margin, fly a solved path in the nominal scene) against the same steps made
 * by hand, its outcomes and its argument errors, and tp_fly's defaults for NULL options. The
 * scenarios directory is argv[1], else $TETHERPLAN_SCENARIOS, else derived from __FILE__
 * (<repo>/tests/capi/... -> <repo>/scenarios), else "../scenarios". Prints "N passed, M failed"
 * and returns non-zero on any failure. */

#include "tetherplan.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

static char g_tunnel[4096];
static char g_corridor_turn[4096];

/* A non-NULL pointer value to preset handle outputs with (never dereferenced). */
static int g_dummy_object;
#define DUMMY(type) ((type*)(void*)&g_dummy_object)

static void find_tunnel(int argc, char** argv) {
  char scenarios[4000];
  find_scenario_dir(argc, argv, scenarios, sizeof scenarios);
  snprintf(g_tunnel, sizeof g_tunnel, "%s/tunnel/scenario.yaml", scenarios);
  snprintf(g_corridor_turn, sizeof g_corridor_turn, "%s/corridor_turn/scenario.yaml", scenarios);
}

/* The log of a flight as a malloc'ed rows x columns array (NULL on failure). */
static double* flight_log(const tp_flight* flight, size_t* rows, size_t* columns) {
  double* log;
  *rows = *columns = 0;
  if (tp_flight_log(flight, NULL, 0, rows, columns) != TP_ERR_BUFFER_TOO_SMALL || *rows == 0) {
    return NULL;
  }
  log = (double*)malloc(sizeof(double) * *rows * *columns);
  if (log != NULL && tp_flight_log(flight, log, *rows, NULL, NULL) != TP_OK) {
    free(log);
    log = NULL;
  }
  return log;
}

/* Whether column `c` of the log header is a wall-clock figure (the MPC solve times). */
static int is_timed_column(size_t c) {
  const char* header = tp_flight_log_header();
  size_t i = 0;
  while (c > 0 && header[i] != '\0') c -= header[i++] == ',';
  return strncmp(header + i, "mpc_ms", 6) == 0;
}

/* Two flights made the same way: same validity, waypoints, trajectories and log bit for bit
 * (the MPC's wall-clock solve times aside). */
static int same_flight(const tp_flight* a, const tp_flight* b) {
  tp_flight_summary sa, sb;
  size_t rows_a, rows_b, columns_a, columns_b, r, c;
  double *log_a, *log_b;
  int same;
  if (tp_flight_summary_get(a, &sa) != TP_OK || tp_flight_summary_get(b, &sb) != TP_OK) return 0;
  same = sa.valid == sb.valid && sa.refinements == sb.refinements && sa.waypoints == sb.waypoints &&
         sa.flight_time == sb.flight_time && sa.samples == sb.samples &&
         sa.position_error_rms_overall == sb.position_error_rms_overall &&
         sa.min_clearance == sb.min_clearance && sa.collisions == sb.collisions;
  log_a = flight_log(a, &rows_a, &columns_a);
  log_b = flight_log(b, &rows_b, &columns_b);
  same = same && log_a != NULL && log_b != NULL && rows_a == rows_b && columns_a == columns_b;
  for (r = 0; same && r < rows_a; ++r) {
    for (c = 0; c < columns_a; ++c) {
      const double x = log_a[r * columns_a + c], y = log_b[r * columns_a + c];
      /* NaN cells (e.g. the rope's lowest point when taut) compare equal to NaN */
      if (!is_timed_column(c) && x != y && !(x != x && y != y)) same = 0;
    }
  }
  free(log_a);
  free(log_b);
  return same;
}

static int same_formation(const tp_path* a, const tp_path* b) {
  size_t na = 0, nb = 0;
  double *fa, *fb;
  int same;
  if (tp_path_formation(a, NULL, 0, &na) != TP_ERR_BUFFER_TOO_SMALL) return 0;
  if (tp_path_formation(b, NULL, 0, &nb) != TP_ERR_BUFFER_TOO_SMALL || na != nb) return 0;
  fa = (double*)malloc(sizeof(double) * 6 * na);
  fb = (double*)malloc(sizeof(double) * 6 * nb);
  same = fa != NULL && fb != NULL && tp_path_formation(a, fa, na, NULL) == TP_OK &&
         tp_path_formation(b, fb, nb, NULL) == TP_OK &&
         memcmp(fa, fb, sizeof(double) * 6 * na) == 0;
  free(fa);
  free(fb);
  return same;
}

/* tp_fly_plan with the default fly options is exactly tp_scene_with_margin(0.02) + tp_plan +
 * tp_fly. The scenario's planning settings, with limits never reached, so that both plans end
 * on their own (same seed, same path) at any machine speed. */
static void test_fly_plan_matches_the_steps(const tp_scene* scene) {
  tp_path *path = DUMMY(tp_path), *by_hand = NULL;
  tp_flight *flight = DUMMY(tp_flight), *by_hand_flight = NULL;
  tp_scene* grown = NULL;
  tp_flight_summary summary;
  tp_plan_options plan_opts;
  int status = -1;

  plan_opts.version = TP_PLAN_OPTIONS_VERSION;
  CHECK(tp_scene_plan_options(scene, &plan_opts) == TP_OK);
  plan_opts.time_limit = 3600;
  plan_opts.simplify_time = 3600;
  CHECK(tp_fly_plan(scene, &plan_opts, NULL, &path, &flight) == TP_OK);
  CHECK(path != NULL && path != DUMMY(tp_path) && flight != NULL && flight != DUMMY(tp_flight));
  if (path == NULL || path == DUMMY(tp_path) || flight == NULL || flight == DUMMY(tp_flight)) {
    return;
  }
  CHECK(tp_path_outcome(path, &status, NULL) == TP_OK && status == TP_PLAN_SOLVED);
  CHECK(tp_flight_summary_get(flight, &summary) == TP_OK);
  CHECK(summary.valid == 1 && summary.collisions == 0 && summary.taut_samples == 0);
  CHECK(summary.samples > 0 && summary.min_clearance > 0);

  CHECK(tp_scene_with_margin(scene, 0.02, &grown) == TP_OK && grown != NULL);
  CHECK(tp_plan(grown, &plan_opts, &by_hand) == TP_OK && by_hand != NULL);
  if (by_hand != NULL) {
    CHECK(same_formation(path, by_hand));
    CHECK(tp_fly(scene, by_hand, NULL, &by_hand_flight) == TP_OK && by_hand_flight != NULL);
    if (by_hand_flight != NULL) CHECK(same_flight(flight, by_hand_flight));
  }
  tp_flight_free(by_hand_flight);
  tp_path_free(by_hand);
  tp_scene_free(grown);
  tp_flight_free(flight);
  tp_path_free(path);
}

/* tp_fly with NULL options flies with tp_fly_options_init + tp_scene_fly_options. */
static void test_fly_defaults(const tp_scene* scene) {
  tp_path* path = NULL;
  tp_flight *by_default = NULL, *explicit_flight = NULL;
  tp_fly_options opts;

  CHECK(tp_fly_plan(scene, NULL, NULL, &path, &by_default) == TP_OK && path != NULL);
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_fly_options(scene, &opts) == TP_OK);
  if (path != NULL) {
    CHECK(tp_fly(scene, path, &opts, &explicit_flight) == TP_OK && explicit_flight != NULL);
  }
  if (by_default != NULL && explicit_flight != NULL) {
    CHECK(same_flight(by_default, explicit_flight));
  }
  tp_flight_free(explicit_flight);
  tp_flight_free(by_default);
  tp_path_free(path);
}

static int g_progress_calls = 0;
static double g_progress_last = -1;
static void on_progress(double fraction, void* user) {
  (void)user;
  ++g_progress_calls;
  g_progress_last = fraction;
}

/* Explicit options: the planner's settings and the flight's reach the pipeline. */
static void test_fly_plan_options(const tp_scene* scene) {
  tp_plan_options plan_opts;
  tp_fly_options fly_opts;
  tp_scene* grown = NULL;
  tp_path *path = NULL, *by_hand = NULL;
  tp_flight* flight = NULL;
  tp_flight_summary summary;
  int status = -1;

  CHECK(tp_plan_options_init(&plan_opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_plan_options(scene, &plan_opts) == TP_OK);
  plan_opts.seed = 2;
  /* Limits never reached, so that both plans below end on their own (same seed, same path) at
   * any machine speed: rrt stops at its first solution, the simplifier after its rounds. */
  plan_opts.time_limit = 3600;
  plan_opts.simplify_time = 3600;
  CHECK(tp_fly_options_init(&fly_opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_fly_options(scene, &fly_opts) == TP_OK);
  fly_opts.tracking_margin = 0.03;
  fly_opts.hover_after = 0.5;
  fly_opts.progress = on_progress;
  CHECK(tp_fly_plan(scene, &plan_opts, &fly_opts, &path, &flight) == TP_OK);
  CHECK(path != NULL && flight != NULL);
  CHECK(g_progress_calls > 0 && g_progress_last == 1.0);
  if (path != NULL) CHECK(tp_path_outcome(path, &status, NULL) == TP_OK);
  CHECK(status == TP_PLAN_SOLVED);
  if (flight != NULL) {
    CHECK(tp_flight_summary_get(flight, &summary) == TP_OK && summary.valid == 1);
    CHECK(near(summary.simulated_time, summary.flight_time + 0.5, 0.002));
  }
  /* the path is the one planned with these settings in the scene grown by 3 cm */
  CHECK(tp_scene_with_margin(scene, 0.03, &grown) == TP_OK);
  CHECK(tp_plan(grown, &plan_opts, &by_hand) == TP_OK);
  if (path != NULL && by_hand != NULL) CHECK(same_formation(path, by_hand));
  tp_path_free(by_hand);
  tp_scene_free(grown);
  tp_flight_free(flight);
  tp_path_free(path);
}

/* A path that is not solved is no error: a new path, no flight. */
static void test_fly_plan_unsolved(const tp_scene* scene) {
  tp_plan_options opts;
  tp_scene_info info;
  tp_path* path = DUMMY(tp_path);
  tp_flight* flight = DUMMY(tp_flight);
  int status = -1, rule = -1;

  CHECK(tp_scene_get_info(scene, &info) == TP_OK);
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.override_endpoints = 1;
  memcpy(opts.start, info.start, sizeof opts.start);
  memcpy(opts.goal, info.goal, sizeof opts.goal);
  opts.goal[4] = 1.15; /* distance above max */
  CHECK(tp_fly_plan(scene, &opts, NULL, &path, &flight) == TP_OK);
  CHECK(path != NULL && path != DUMMY(tp_path) && flight == NULL);
  if (path != NULL && path != DUMMY(tp_path)) {
    CHECK(tp_path_outcome(path, &status, &rule) == TP_OK);
    CHECK(status == TP_PLAN_INVALID_GOAL && rule == TP_RULE_DISTANCE_ABOVE_MAX);
    tp_path_free(path);
  }
}

/* Every failure leaves both outputs NULL. */
#define CHECK_FLY_PLAN_ERROR(scene, plan_opts, fly_opts, expected, word)                     \
  do {                                                                                       \
    tp_path* path_ = DUMMY(tp_path);                                                         \
    tp_flight* flight_ = DUMMY(tp_flight);                                                   \
    CHECK_ERROR(tp_fly_plan((scene), (plan_opts), (fly_opts), &path_, &flight_), (expected), \
                "tp_fly_plan", (word), NULL);                                                \
    CHECK(path_ == NULL && flight_ == NULL);                                                 \
  } while (0)

static void test_fly_plan_errors(const tp_scene* scene) {
  tp_plan_options plan_opts;
  tp_fly_options fly_opts;
  tp_path* path = DUMMY(tp_path);
  tp_flight* flight = DUMMY(tp_flight);

  CHECK_FLY_PLAN_ERROR(NULL, NULL, NULL, TP_ERR_NULL_POINTER, "scene");
  CHECK_ERROR(tp_fly_plan(scene, NULL, NULL, NULL, &flight), TP_ERR_NULL_POINTER, "tp_fly_plan",
              "out_path", NULL);
  CHECK(flight == NULL);
  CHECK_ERROR(tp_fly_plan(scene, NULL, NULL, &path, NULL), TP_ERR_NULL_POINTER, "tp_fly_plan",
              "out_flight", NULL);
  CHECK(path == NULL);

  CHECK(tp_fly_options_init(&fly_opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  fly_opts.version = 0;
  CHECK_FLY_PLAN_ERROR(scene, NULL, &fly_opts, TP_ERR_VERSION, "version 0");
  CHECK(tp_fly_options_init(&fly_opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  fly_opts.tracking_margin = -0.01;
  CHECK_FLY_PLAN_ERROR(scene, NULL, &fly_opts, TP_ERR_INVALID_ARGUMENT, "tracking_margin");
  CHECK(tp_fly_options_init(&fly_opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  fly_opts.v_max = 0;
  CHECK_FLY_PLAN_ERROR(scene, NULL, &fly_opts, TP_ERR_INVALID_ARGUMENT, "v_max");
  CHECK(tp_fly_options_init(&fly_opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  fly_opts.physics_rate = -1;
  CHECK_FLY_PLAN_ERROR(scene, NULL, &fly_opts, TP_ERR_INVALID_ARGUMENT, "physics_rate");

  CHECK(tp_plan_options_init(&plan_opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  plan_opts.version = 7;
  CHECK_FLY_PLAN_ERROR(scene, &plan_opts, NULL, TP_ERR_VERSION, "tp_plan_options");
  CHECK(tp_plan_options_init(&plan_opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  plan_opts.algorithm = NULL;
  CHECK_FLY_PLAN_ERROR(scene, &plan_opts, NULL, TP_ERR_NULL_POINTER, "algorithm");
  CHECK(tp_plan_options_init(&plan_opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  plan_opts.algorithm = "no_such_planner";
  CHECK_FLY_PLAN_ERROR(scene, &plan_opts, NULL, TP_ERR_INVALID_ARGUMENT, "no_such_planner");
  CHECK(tp_plan_options_init(&plan_opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  plan_opts.override_endpoints = 1;
  plan_opts.goal[0] = NAN;
  CHECK_FLY_PLAN_ERROR(scene, &plan_opts, NULL, TP_ERR_INVALID_ARGUMENT, "goal");
}

/* The rope's node positions may differ from the UAV positions of the same row by no more than
 * this (m): the dynamic rope's end nodes are set to the UAVs' positions every physics step and
 * logged from the same state, the static rope's are those positions. */
#define MOUNT_TOLERANCE_M 1e-9

/* A malloc'ed rows x columns table of a tp_flight_rope_* reader (NULL on failure). */
typedef int (*table_fn)(const tp_flight*, double*, size_t, size_t*, size_t*);
static double* read_table(table_fn read, const tp_flight* flight, size_t* rows, size_t* columns) {
  double* table;
  *rows = *columns = 0;
  if (read(flight, NULL, 0, rows, columns) != TP_ERR_BUFFER_TOO_SMALL || *rows == 0) return NULL;
  table = (double*)malloc(sizeof(double) * *rows * *columns);
  if (table != NULL && read(flight, table, *rows, NULL, NULL) != TP_OK) {
    free(table);
    table = NULL;
  }
  return table;
}

/* Version-3 defaults, and that versions 1-2 leave the version-3 fields alone. */
static void test_fly_options_version3(void) {
  tp_fly_options opts;
  CHECK(TP_FLY_OPTIONS_VERSION == 3);
  CHECK(tp_fly_options_init(&opts, 3) == TP_OK);
  CHECK(opts.rope_model == TP_ROPE_DYNAMIC && opts.plant_model == TP_PLANT_SCENARIO);
  CHECK(opts.monitor_rope == 1 && opts.rope_nodes == 20 && opts.rope_substeps >= 1);
  CHECK(opts.rope_iterations >= 1 && opts.rope_radius > 0 && opts.rope_compliance > 0);
  CHECK(opts.certify_repair == 1 && opts.certify_max_rounds == 5);
  CHECK(opts.certify_speed_step == 0.8);
  memset(&opts, 0xAB, sizeof opts);
  CHECK(tp_fly_options_init(&opts, 2) == TP_OK);
  CHECK(opts.version == 2 && opts.cancel == NULL);
  CHECK(opts.rope_model == (int)0xABABABAB && opts.rope_nodes == (int)0xABABABAB);
  CHECK(opts.certify_max_rounds == (int)0xABABABAB);
}

/* The rope log: its header, row for row with tp_flight_log, finite values. */
static void check_rope_log(const tp_flight* flight, size_t log_rows) {
  size_t rows = 0, columns = 0, r, c;
  double* rope = read_table(tp_flight_rope_log, flight, &rows, &columns);
  int finite = 1;
  CHECK(strcmp(tp_flight_rope_log_header(),
               "rope_clearance_m,rope_deviation_m,rope_outside_body_m,tension1_n,tension2_n") == 0);
  CHECK(rope != NULL && rows == log_rows && columns == 5);
  for (r = 0; rope != NULL && r < rows; ++r) {
    for (c = 0; c < columns; ++c) finite &= isfinite(rope[r * columns + c]) != 0;
    finite &= rope[r * columns + 1] >= 0 && rope[r * columns + 2] >= 0;
  }
  CHECK(finite);
  free(rope);
}

/* The nodes: t and N nodes per logged row, node 0 at UAV1 and node N-1 at UAV2. */
static void check_rope_nodes(const tp_flight* flight, int nodes) {
  size_t rows = 0, columns = 0, log_rows = 0, log_columns = 0, r;
  double* log = flight_log(flight, &log_rows, &log_columns);
  double* table = read_table(tp_flight_rope_nodes, flight, &rows, &columns);
  double worst = 0;
  int same_t = 1;
  CHECK(log != NULL && table != NULL && rows == log_rows);
  CHECK(columns == 1 + 3 * (size_t)nodes);
  for (r = 0; log != NULL && table != NULL && r < rows && columns == 1 + 3 * (size_t)nodes; ++r) {
    const double* row = table + r * columns;
    const double* sample = log + r * log_columns; /* t, x1, y1, z1, x2, y2, z2, ... */
    int k;
    same_t &= row[0] == sample[0];
    for (k = 0; k < 3; ++k) {
      worst = fmax(worst, fabs(row[1 + k] - sample[1 + k]));
      worst = fmax(worst, fabs(row[1 + 3 * (nodes - 1) + k] - sample[4 + k]));
    }
  }
  CHECK(same_t);
  CHECK(worst <= MOUNT_TOLERANCE_M);
  check_rope_log(flight, log_rows);
  free(table);
  free(log);
}

/* rope.csv: the header t,x0,y0,z0,...,x{N-1},y{N-1},z{N-1} and a line per logged sample. */
static void check_rope_csv(const tp_flight* flight, int nodes, size_t samples) {
  const char* file = "/tmp/tetherplan_test_capi_fly_rope.csv";
  char want[8192], line[8192];
  size_t used = 0, lines = 0;
  int k, ch;
  FILE* f;
  used += (size_t)snprintf(want, sizeof want, "t");
  for (k = 0; k < nodes && used < sizeof want; ++k) {
    used += (size_t)snprintf(want + used, sizeof want - used, ",x%d,y%d,z%d", k, k, k);
  }
  remove(file);
  CHECK(tp_flight_write_rope_csv(flight, file) == TP_OK);
  f = fopen(file, "rb");
  CHECK(f != NULL);
  if (f == NULL) return;
  CHECK(fgets(line, sizeof line, f) != NULL);
  line[strcspn(line, "\r\n")] = '\0';
  CHECK(strcmp(line, want) == 0);
  while ((ch = fgetc(f)) != EOF) lines += ch == '\n';
  fclose(f);
  CHECK(lines == samples);
  remove(file);
  CHECK_ERROR(tp_flight_write_rope_csv(flight, "/tmp/tetherplan_no_such_dir/rope.csv"), TP_ERR_IO,
              "tp_flight_write_rope_csv", NULL, NULL);
  CHECK_ERROR(tp_flight_write_rope_csv(flight, NULL), TP_ERR_NULL_POINTER,
              "tp_flight_write_rope_csv", "rope_csv", NULL);
}

/* A version-3 flight flies the dynamic rope and the scenario's plant and reports them; the same
 * path flown with a version-2 struct flies the static rope and the nominal plant. */
static void test_flight_rope(const tp_scene* scene) {
  tp_path* path = NULL;
  tp_flight *dynamic = NULL, *old = NULL;
  tp_fly_options opts;
  tp_flight_rope_summary rope;
  tp_flight_summary summary;

  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_fly_options(scene, &opts) == TP_OK);
  opts.hover_after = 0.5;
  CHECK(tp_fly_plan(scene, NULL, &opts, &path, &dynamic) == TP_OK && dynamic != NULL);
  if (dynamic == NULL) {
    tp_path_free(path);
    return;
  }
  CHECK(tp_flight_summary_get(dynamic, &summary) == TP_OK && summary.valid == 1);
  CHECK(tp_flight_rope_summary_get(dynamic, &rope) == TP_OK);
  CHECK(rope.rope_model == TP_ROPE_DYNAMIC && rope.plant_model == TP_PLANT_SCENARIO);
  CHECK(rope.monitored == 1 && rope.nodes == 20);
  CHECK(rope.deviation_max > 0 && rope.tension_max[0] > 0 && rope.tension_max[1] > 0);
  CHECK(rope.clearance_min > 0 && isfinite(rope.clearance_min) && rope.rope_collisions == 0);
  CHECK(rope.outside_body_max >= 0 && rope.outside_body_samples >= 0);
  check_rope_nodes(dynamic, rope.nodes);
  check_rope_csv(dynamic, rope.nodes, (size_t)summary.samples);
  CHECK_ERROR(tp_flight_rope_summary_get(NULL, &rope), TP_ERR_NULL_POINTER,
              "tp_flight_rope_summary_get", "flight", NULL);

  CHECK(tp_fly_options_init(&opts, 2) == TP_OK);
  CHECK(tp_scene_fly_options(scene, &opts) == TP_OK);
  opts.hover_after = 0.5;
  CHECK(tp_fly(scene, path, &opts, &old) == TP_OK && old != NULL);
  if (old != NULL) {
    CHECK(tp_flight_rope_summary_get(old, &rope) == TP_OK);
    CHECK(rope.rope_model == TP_ROPE_STATIC && rope.plant_model == TP_PLANT_NOMINAL);
    CHECK(rope.nodes == 20 && rope.deviation_max == 0);
    CHECK(rope.tension_max[0] == 0 && rope.tension_max[1] == 0);
    check_rope_nodes(old, rope.nodes);
  }
  tp_flight_free(old);
  tp_flight_free(dynamic);
  tp_path_free(path);
}

/* corridor_turn's path (RRT, seed 1, planned in the grown body; the time limits are never
 * reached, so the clock does not shape the path) flown with the version-3 defaults at v_max =
 * 2 m/s (at the scenario's 1 m/s the rope stays inside): at full speed the dynamic rope swings
 * out of the certified body, slower rounds bring it inside; without repair rounds it stays out,
 * and says so. */
static void test_flight_certification(void) {
  tp_scene* scene = NULL;
  tp_path* path = NULL;
  tp_flight *repaired = NULL, *unrepaired = NULL;
  tp_plan_options plan;
  tp_fly_options opts;
  tp_flight_certification c;
  char problem[1024];
  size_t required = 0;

  CHECK(tp_scene_load(&scene, g_corridor_turn) == TP_OK && scene != NULL);
  if (scene == NULL) return;
  plan.version = TP_PLAN_OPTIONS_VERSION;
  CHECK(tp_scene_plan_options(scene, &plan) == TP_OK);
  plan.algorithm = "rrt";
  plan.seed = 1;
  plan.time_limit = 3600;
  plan.simplify_time = 3600;
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_fly_options(scene, &opts) == TP_OK);
  opts.v_max = 2.0;
  CHECK(tp_fly_plan(scene, &plan, &opts, &path, &repaired) == TP_OK && repaired != NULL);
  if (repaired != NULL) {
    opts.certify_max_rounds = 0;
    CHECK(tp_fly(scene, path, &opts, &unrepaired) == TP_OK && unrepaired != NULL);
  }
  if (repaired != NULL) {
    CHECK(tp_flight_certification_get(repaired, &c) == TP_OK);
    CHECK(c.certified == 1 && c.rounds >= 1 && c.rounds <= 5);
    CHECK(c.speed_factor < 1 && fabs(c.speed_factor - pow(0.8, c.rounds)) < 1e-12);
    CHECK(c.outside_body_max_m == 0 && c.rope_clearance_min_m > 0);
    CHECK(tp_flight_certification_problem(repaired, problem, sizeof problem, &required) == TP_OK);
    CHECK(required == 1 && problem[0] == '\0');
    printf("corridor_turn certified after %d round(s) at speed factor %g\n", c.rounds,
           c.speed_factor);
  }
  if (unrepaired != NULL) {
    CHECK(tp_flight_certification_get(unrepaired, &c) == TP_OK);
    CHECK(c.certified == 0 && c.rounds == 0 && c.speed_factor == 1);
    CHECK(c.outside_body_max_m > 0);
    CHECK(tp_flight_certification_problem(unrepaired, problem, sizeof problem, &required) == TP_OK);
    CHECK(required > 1 && strlen(problem) + 1 == required);
    CHECK(strstr(problem, "certified body") != NULL);
    CHECK(tp_flight_certification_problem(unrepaired, problem, 1, &required) ==
          TP_ERR_BUFFER_TOO_SMALL);
  }
  CHECK_ERROR(tp_flight_certification_get(NULL, &c), TP_ERR_NULL_POINTER,
              "tp_flight_certification_get", "flight", NULL);
  tp_flight_free(unrepaired);
  tp_flight_free(repaired);
  tp_path_free(path);
  tp_scene_free(scene);
}

int main(int argc, char** argv) {
  tp_scene* scene = NULL;
  find_tunnel(argc, argv);
  CHECK(tp_scene_load(&scene, g_tunnel) == TP_OK && scene != NULL);
  if (scene == NULL) {
    fprintf(stderr, "cannot load %s: %s\n", g_tunnel, tp_last_error());
    return check_report();
  }
  test_fly_plan_errors(scene);
  test_fly_plan_unsolved(scene);
  test_fly_plan_matches_the_steps(scene);
  test_fly_defaults(scene);
  test_fly_plan_options(scene);
  test_fly_options_version3();
  test_flight_rope(scene);
  test_flight_certification();
  tp_scene_free(scene);
  return check_report();
}
