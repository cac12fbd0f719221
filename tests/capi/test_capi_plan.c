/* Tests of the C ABI from C99, past the geometry part: scenes (loading errors, state validity,
 * info, name, obstacle meshes, margins), planning (options, outcomes, the check budget, paths from
 * waypoints, JSON), trajectories and synchronized execution, MPC, and flying a plan (summary, log,
 * CSV). No check races the clock: plans that must succeed get a time limit they never reach and a
 * check budget that ends them deterministically if they do not. Uses only
 * tetherplan.h and the C library. The scenarios directory is argv[1], else $TETHERPLAN_SCENARIOS,
 * else derived from __FILE__ (<repo>/tests/capi/... -> <repo>/scenarios), else "../scenarios".
 * Writes scratch files under /tmp and removes them. Prints "N passed, M failed" and returns
 * non-zero on any failure. */

#include "tetherplan.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

static const double kPi = 3.14159265358979323846;
/* A time limit (s) no plan here reaches, and a check budget every plan that must succeed stays
 * well within (the tunnel plan makes about 6,500 queries): a plan that does not succeed ends on
 * the budget, the same way at any machine speed. */
static const double kNeverReachedS = 60;
static const long long kCheckBudget = 100000;
/* The most queries one planner iteration makes past a spent budget here, with room to spare
 * (prm: a milestone with its connections, measured at most 150). */
static const long long kIterationChecks = 1000;
static const double kDeg = 3.14159265358979323846 / 180.0;

static char g_scenarios[4000];
static char g_tunnel[4096];

/* A non-NULL pointer value to preset handle outputs with (never dereferenced). */
static int g_dummy_object;
#define DUMMY(type) ((type*)(void*)&g_dummy_object)

static int file_exists(const char* path) {
  FILE* f = fopen(path, "rb");
  if (f == NULL) return 0;
  fclose(f);
  return 1;
}

static int write_file(const char* path, const char* text) {
  FILE* f = fopen(path, "wb");
  if (f == NULL) return 0;
  fputs(text, f);
  return fclose(f) == 0;
}

/* The first line of a file, without the newline, into line[capacity]; 0 if unreadable. */
static int first_line(const char* path, char* line, size_t capacity) {
  FILE* f = fopen(path, "rb");
  size_t n;
  if (f == NULL) return 0;
  if (fgets(line, (int)capacity, f) == NULL) {
    fclose(f);
    return 0;
  }
  fclose(f);
  n = strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r')) line[--n] = '\0';
  return 1;
}

static size_t count_char(const char* text, char c) {
  size_t n = 0;
  for (; *text; ++text) n += (*text == c);
  return n;
}

static void find_scenarios(int argc, char** argv) {
  find_scenario_dir(argc, argv, g_scenarios, sizeof g_scenarios);
  snprintf(g_tunnel, sizeof g_tunnel, "%s/tunnel/scenario.yaml", g_scenarios);
}

/* A minimal valid scenario around `obstacles_yaml` ("" for none). */
static void scenario_text(char* out, size_t capacity, const char* rope_length,
                          const char* obstacles_yaml) {
  snprintf(out, capacity,
           "name: scratch\n"
           "rope_length: %s\n"
           "uav_radius: 0.08\n"
           "bounds: {min: [-5, -5, -5], max: [5, 5, 5]}\n"
           "distance: [0.3, 1.1]\n"
           "%s"
           "start: [-4, 0, 0, 0, 0.5, 0]\n"
           "goal: [4, 0, 0, 0, 0.5, 0]\n",
           rope_length, obstacles_yaml);
}

/* ---- scene loading --------------------------------------------------------------------------- */

static void test_scene_load_errors(void) {
  const char* malformed = "/tmp/tetherplan_test_capi_plan_malformed.yaml";
  const char* bad_value = "/tmp/tetherplan_test_capi_plan_bad_value.yaml";
  const char* not_number = "/tmp/tetherplan_test_capi_plan_not_number.yaml";
  const char* unknown_key = "/tmp/tetherplan_test_capi_plan_unknown_key.yaml";
  const char* missing_mesh = "/tmp/tetherplan_test_capi_plan_missing_mesh.yaml";
  const char* not_a_map = "/tmp/tetherplan_test_capi_plan_not_a_map.yaml";
  char text[2048];
  tp_scene* scene;

  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, NULL), TP_ERR_NULL_POINTER, "tp_scene_load", "path", "NULL");
  CHECK(scene == NULL);
  CHECK_ERROR(tp_scene_load(NULL, g_tunnel), TP_ERR_NULL_POINTER, "tp_scene_load", "out", "NULL");

  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, "/nonexistent/tetherplan/scenario.yaml"), TP_ERR_IO,
              "tp_scene_load", "/nonexistent/tetherplan/scenario.yaml", "no such file");
  CHECK(scene == NULL);
  /* a directory is not a scenario file */
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, "/tmp"), TP_ERR_IO, "tp_scene_load", "/tmp", NULL);
  CHECK(scene == NULL);

  CHECK(write_file(malformed, "name: [unclosed\nrope_length: 1.2\n  : :\n"));
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, malformed), TP_ERR_PARSE, "tp_scene_load", malformed, "YAML");
  CHECK(scene == NULL);
  CHECK(write_file(not_a_map, "- 1\n- 2\n"));
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, not_a_map), TP_ERR_PARSE, "tp_scene_load", not_a_map,
              "mapping");
  CHECK(scene == NULL);

  scenario_text(text, sizeof text, "-1.5", "");
  CHECK(write_file(bad_value, text));
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, bad_value), TP_ERR_INVALID_ARGUMENT, "tp_scene_load",
              "'rope_length'", bad_value);
  CHECK(scene == NULL);
  CHECK(strstr(tp_last_error(), "-1.5") != NULL); /* ... and the value */

  scenario_text(text, sizeof text, "long", "");
  CHECK(write_file(not_number, text));
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, not_number), TP_ERR_INVALID_ARGUMENT, "tp_scene_load",
              "'rope_length'", "'long'");
  CHECK(scene == NULL);

  scenario_text(text, sizeof text, "1.2", "colour: blue\n");
  CHECK(write_file(unknown_key, text));
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, unknown_key), TP_ERR_INVALID_ARGUMENT, "tp_scene_load",
              "'colour'", "unknown key");
  CHECK(scene == NULL);

  scenario_text(text, sizeof text, "1.2", "obstacles:\n  - mesh: tetherplan_no_such_mesh.stl\n");
  CHECK(write_file(missing_mesh, text));
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load(&scene, missing_mesh), TP_ERR_INVALID_ARGUMENT, "tp_scene_load",
              "obstacles[0].mesh", "tetherplan_no_such_mesh.stl");
  CHECK(scene == NULL);

  /* a valid scratch scenario without obstacles loads */
  scenario_text(text, sizeof text, "1.2", "");
  CHECK(write_file(bad_value, text));
  scene = NULL;
  CHECK(tp_scene_load(&scene, bad_value) == TP_OK && scene != NULL);
  if (scene != NULL) {
    tp_scene_info info;
    const double state[6] = {0, 0, 0, 0, 0.5, 0};
    int rule = -1;
    CHECK(tp_scene_get_info(scene, &info) == TP_OK && info.obstacle_count == 0);
    CHECK(tp_scene_check(scene, state, &rule) == TP_OK && rule == TP_RULE_VALID);
  }
  tp_scene_free(scene);

  tp_scene_free(NULL); /* a no-op */
  remove(malformed);
  remove(bad_value);
  remove(not_number);
  remove(unknown_key);
  remove(missing_mesh);
  remove(not_a_map);
}

/* The 12 triangles of the box [lo, hi] in ASCII STL facets, outward (inward if `inward`). */
static void write_box_facets(FILE* f, const double lo[3], const double hi[3], int inward) {
  /* corners of the unit cube [-1, 1]^3, counter-clockwise seen from outside */
  static const int faces[12][3][3] = {
      {{-1, -1, -1}, {-1, 1, 1}, {-1, 1, -1}}, {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}},
      {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}},    {{1, -1, -1}, {1, 1, 1}, {1, -1, 1}},
      {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}}, {{-1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},
      {{-1, 1, -1}, {1, 1, 1}, {1, 1, -1}},    {{-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}},
      {{-1, -1, -1}, {1, 1, -1}, {1, -1, -1}}, {{-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}},
      {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}},    {{-1, -1, 1}, {1, 1, 1}, {-1, 1, 1}}};
  static const int order[2][3] = {{0, 1, 2}, {0, 2, 1}};
  int i, j, k;
  for (i = 0; i < 12; ++i) {
    fprintf(f, "facet normal 0 0 0\nouter loop\n");
    for (j = 0; j < 3; ++j) {
      const int* corner = faces[i][order[inward ? 1 : 0][j]];
      fprintf(f, "vertex");
      for (k = 0; k < 3; ++k) fprintf(f, " %.17g", corner[k] < 0 ? lo[k] : hi[k]);
      fprintf(f, "\n");
    }
    fprintf(f, "endloop\nendfacet\n");
  }
}

/* Loads a scratch scenario (scenario_text) whose one obstacle is the n boxes [lo[i], hi[i]]
 * (inward where inward[i]) in one ASCII STL, then removes its files; NULL on failure. */
static tp_scene* load_box_scene(const char* name, size_t n, const double lo[][3],
                                const double hi[][3], const int* inward) {
  char stl[256], yaml[256], obstacles[512], text[2048];
  tp_scene* scene = NULL;
  FILE* f;
  size_t i;
  snprintf(stl, sizeof stl, "/tmp/tetherplan_test_capi_plan_%s.stl", name);
  snprintf(yaml, sizeof yaml, "/tmp/tetherplan_test_capi_plan_%s.yaml", name);
  f = fopen(stl, "wb");
  CHECK(f != NULL);
  if (f == NULL) return NULL;
  fprintf(f, "solid %s\n", name);
  for (i = 0; i < n; ++i) write_box_facets(f, lo[i], hi[i], inward[i]);
  fprintf(f, "endsolid %s\n", name);
  fclose(f);
  snprintf(obstacles, sizeof obstacles, "obstacles:\n  - mesh: tetherplan_test_capi_plan_%s.stl\n",
           name);
  scenario_text(text, sizeof text, "1.2", obstacles);
  CHECK(write_file(yaml, text));
  CHECK(tp_scene_load(&scene, yaml) == TP_OK && scene != NULL);
  remove(stl);
  remove(yaml);
  return scene;
}

/* A closed, outward-oriented cube [-2, 2]^3 in ASCII STL: a state centred inside it with a small
 * body touches no surface, so it is INSIDE_OBSTACLE rather than COLLISION. */
static void test_inside_obstacle(void) {
  const double lo[1][3] = {{-2, -2, -2}}, hi[1][3] = {{2, 2, 2}};
  const int outward[1] = {0};
  tp_scene* scene = load_box_scene("cube", 1, lo, hi, outward);
  int rule = -1;
  if (scene != NULL) {
    const double inside[6] = {0, 0, 0, 0.3, 0.4, 0.1};
    const double across[6] = {0, 0, 2, 0, 0.5, 0}; /* through the top face */
    const double outside[6] = {3.5, 0, 0, 0, 0.5, 0};
    double vertices[8 * 3];
    int32_t triangles[12 * 3];
    size_t nv = 0, nt = 0;
    CHECK(tp_scene_check(scene, inside, &rule) == TP_OK && rule == TP_RULE_INSIDE_OBSTACLE);
    CHECK(tp_scene_check(scene, across, &rule) == TP_OK && rule == TP_RULE_COLLISION);
    CHECK(tp_scene_check(scene, outside, &rule) == TP_OK && rule == TP_RULE_VALID);
    /* the STL's corners are welded: 8 vertices, 12 triangles */
    CHECK(tp_scene_obstacle_mesh(scene, 0, vertices, 8, &nv, triangles, 12, &nt) == TP_OK);
    CHECK(nv == 8 && nt == 12);
  }
  tp_scene_free(scene);
}

/* ---- scene queries --------------------------------------------------------------------------- */

static void test_scene_queries(const tp_scene* scene) {
  tp_scene_info info;
  int rule = -1;
  size_t i;

  memset(&info, 0, sizeof info);
  CHECK(tp_scene_get_info(scene, &info) == TP_OK);
  CHECK(info.rope_length == 1.2);
  CHECK(info.body.version == TP_BODY_OPTIONS_VERSION && info.body.uav_radius == 0.08 &&
        info.body.horizontal_offset == 0.05 && info.body.thickness == 0.1 &&
        info.body.vertical_margin == 0.03 && info.body.directions == 24);
  CHECK(info.bounds_min[0] == -1.5 && info.bounds_min[1] == -3.0 && info.bounds_min[2] == 0.0);
  CHECK(info.bounds_max[0] == 3.5 && info.bounds_max[1] == 3.0 && info.bounds_max[2] == 3.0);
  CHECK(info.limits.distance_min == 0.3 && info.limits.distance_max == 1.1);
  CHECK(near(info.limits.theta_min, -60 * kDeg, 1e-15) &&
        near(info.limits.theta_max, 60 * kDeg, 1e-15));
  CHECK(info.start[0] == -1.0 && info.start[1] == 1.2 && info.start[2] == 1.9 &&
        near(info.start[3], kPi / 2, 1e-15) && info.start[4] == 0.7 && info.start[5] == 0.0);
  CHECK(info.goal[0] == 3.0 && info.goal[1] == -1.2 && info.goal[2] == 0.8 &&
        near(info.goal[3], kPi / 2, 1e-15) && info.goal[4] == 0.7 && info.goal[5] == 0.0);
  CHECK(info.obstacle_count == 2);
  CHECK(info.v_max == 1.0 && info.a_max == 2.0); /* the defaults: tunnel has no limits key */
  CHECK_ERROR(tp_scene_get_info(NULL, &info), TP_ERR_NULL_POINTER, "tp_scene_get_info", "scene",
              NULL);
  CHECK_ERROR(tp_scene_get_info(scene, NULL), TP_ERR_NULL_POINTER, "tp_scene_get_info", "out",
              NULL);

  /* tp_scene_check: every reachable rule */
  {
    double s[6];
    memcpy(s, info.start, sizeof s);
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_VALID);
    CHECK(tp_scene_check(scene, info.goal, &rule) == TP_OK && rule == TP_RULE_VALID);
    for (i = 0; i < 6; ++i) {
      memcpy(s, info.start, sizeof s);
      s[i] = (i % 2) ? INFINITY : NAN;
      rule = -1;
      CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_NON_FINITE);
    }
    memcpy(s, info.start, sizeof s);
    s[0] = 10.0;
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_OUT_OF_BOUNDS);
    s[0] = info.start[0];
    s[2] = -0.01;
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_OUT_OF_BOUNDS);
    s[2] = info.start[2];
    s[4] = 1.15; /* above distance_max 1.1, below the rope length */
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_DISTANCE_ABOVE_MAX);
    s[4] = 1.5; /* beyond the rope: the limit is the first rule broken */
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_DISTANCE_ABOVE_MAX);
    s[4] = 0.2;
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_DISTANCE_BELOW_MIN);
    s[4] = 0.7;
    s[5] = 75 * kDeg;
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_THETA_ABOVE_MAX);
    s[5] = -75 * kDeg;
    CHECK(tp_scene_check(scene, s, &rule) == TP_OK && rule == TP_RULE_THETA_BELOW_MIN);
    /* near the floor before the bulkhead; and the centre inside the bulkhead wall */
    {
      const double floor_state[6] = {-1.4, 0, 0.1, kPi / 2, 0.7, 0};
      const double wall_state[6] = {0.05, 2.5, 2.5, 0, 0.3, 0};
      CHECK(tp_scene_check(scene, floor_state, &rule) == TP_OK && rule == TP_RULE_COLLISION);
      CHECK(tp_scene_check(scene, wall_state, &rule) == TP_OK && rule == TP_RULE_COLLISION);
    }
    rule = 42;
    CHECK_ERROR(tp_scene_check(NULL, info.start, &rule), TP_ERR_NULL_POINTER, "tp_scene_check",
                "scene", "NULL");
    CHECK_ERROR(tp_scene_check(scene, NULL, &rule), TP_ERR_NULL_POINTER, "tp_scene_check", "state",
                "NULL");
    CHECK_ERROR(tp_scene_check(scene, info.start, NULL), TP_ERR_NULL_POINTER, "tp_scene_check",
                "out_rule", "NULL");
    CHECK(rule == 42);
  }

  /* tp_scene_check_many agrees with single checks */
  {
    enum { kN = 6 };
    double states[kN * 6];
    int rules[kN + 1];
    int expected[kN] = {TP_RULE_VALID,
                        TP_RULE_VALID,
                        TP_RULE_NON_FINITE,
                        TP_RULE_OUT_OF_BOUNDS,
                        TP_RULE_DISTANCE_ABOVE_MAX,
                        TP_RULE_COLLISION};
    for (i = 0; i < kN; ++i) memcpy(states + 6 * i, info.start, sizeof info.start);
    memcpy(states + 6, info.goal, sizeof info.goal);
    states[6 * 2 + 3] = NAN;
    states[6 * 3 + 1] = -3.5;
    states[6 * 4 + 4] = 1.15;
    states[6 * 5 + 0] = -1.4;
    states[6 * 5 + 1] = 0;
    states[6 * 5 + 2] = 0.1;
    for (i = 0; i <= kN; ++i) rules[i] = -7;
    CHECK(tp_scene_check_many(scene, states, kN, rules) == TP_OK);
    for (i = 0; i < kN; ++i) {
      int single = -1;
      CHECK(rules[i] == expected[i]);
      CHECK(tp_scene_check(scene, states + 6 * i, &single) == TP_OK && single == rules[i]);
    }
    CHECK(rules[kN] == -7); /* nothing beyond n */
    CHECK(tp_scene_check_many(scene, states, 0, rules) == TP_OK);
    CHECK_ERROR(tp_scene_check_many(NULL, states, kN, rules), TP_ERR_NULL_POINTER,
                "tp_scene_check_many", "scene", NULL);
    CHECK_ERROR(tp_scene_check_many(scene, NULL, kN, rules), TP_ERR_NULL_POINTER,
                "tp_scene_check_many", "states", NULL);
    CHECK_ERROR(tp_scene_check_many(scene, states, kN, NULL), TP_ERR_NULL_POINTER,
                "tp_scene_check_many", "out_rules", NULL);
  }

  /* rule strings */
  for (i = 0; i <= TP_RULE_INSIDE_OBSTACLE; ++i) {
    const char* text = tp_state_rule_string((int)i);
    size_t j;
    CHECK(text != NULL && text[0] != '\0' && strcmp(text, "unknown rule") != 0);
    for (j = 0; j < i; ++j) CHECK(strcmp(text, tp_state_rule_string((int)j)) != 0);
  }
  CHECK(strcmp(tp_state_rule_string(-1), "unknown rule") == 0);
  CHECK(strcmp(tp_state_rule_string(10), "unknown rule") == 0);

  /* tp_scene_name: the buffer protocol */
  {
    char name[16];
    size_t required = 0;
    memset(name, 'x', sizeof name);
    CHECK_ERROR(tp_scene_name(scene, NULL, 0, &required), TP_ERR_BUFFER_TOO_SMALL, "tp_scene_name",
                "needed", NULL);
    CHECK(required == 7); /* "tunnel" + NUL */
    required = 0;
    CHECK_ERROR(tp_scene_name(scene, name, 6, &required), TP_ERR_BUFFER_TOO_SMALL, "tp_scene_name",
                "7 needed", NULL);
    CHECK(required == 7 && name[0] == 'x'); /* nothing written */
    CHECK(tp_scene_name(scene, name, 7, &required) == TP_OK && strcmp(name, "tunnel") == 0);
    CHECK(tp_scene_name(scene, name, sizeof name, NULL) == TP_OK && strcmp(name, "tunnel") == 0);
    CHECK(name[8] == 'x');
    CHECK_ERROR(tp_scene_name(scene, NULL, 16, &required), TP_ERR_NULL_POINTER, "tp_scene_name",
                "name", "NULL");
    CHECK_ERROR(tp_scene_name(NULL, name, 16, &required), TP_ERR_NULL_POINTER, "tp_scene_name",
                "scene", "NULL");
  }

  /* tp_scene_obstacle_mesh */
  {
    size_t nv = 0, nt = 0, k;
    double* vertices;
    int32_t* triangles;
    CHECK_ERROR(tp_scene_obstacle_mesh(scene, 0, NULL, 0, &nv, NULL, 0, &nt),
                TP_ERR_BUFFER_TOO_SMALL, "tp_scene_obstacle_mesh", "needed", NULL);
    CHECK(nv == 8 && nt == 12); /* the ground box */
    CHECK_ERROR(tp_scene_obstacle_mesh(scene, 1, NULL, 0, &nv, NULL, 0, &nt),
                TP_ERR_BUFFER_TOO_SMALL, "tp_scene_obstacle_mesh", "needed", NULL);
    CHECK(nv > 8 && nt > 12);
    vertices = (double*)malloc(sizeof(double) * 3 * nv);
    triangles = (int32_t*)malloc(sizeof(int32_t) * 3 * nt);
    CHECK(vertices != NULL && triangles != NULL);
    if (vertices != NULL && triangles != NULL) {
      size_t nv2 = 0, nt2 = 0;
      double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
      int in_range = 1;
      CHECK(tp_scene_obstacle_mesh(scene, 1, vertices, nv, &nv2, triangles, nt, &nt2) == TP_OK);
      CHECK(nv2 == nv && nt2 == nt);
      for (k = 0; k < 3 * nt; ++k) in_range &= triangles[k] >= 0 && (size_t)triangles[k] < nv;
      CHECK(in_range);
      for (k = 0; k < nv; ++k) {
        int a;
        for (a = 0; a < 3; ++a) {
          if (vertices[3 * k + a] < lo[a]) lo[a] = vertices[3 * k + a];
          if (vertices[3 * k + a] > hi[a]) hi[a] = vertices[3 * k + a];
        }
      }
      /* the bulkhead and tube: x 0..2, y -4..4, z 0..4 (world frame) */
      CHECK(near(lo[0], 0, 1e-9) && near(hi[0], 2, 1e-9) && near(lo[1], -4, 1e-9) &&
            near(hi[1], 4, 1e-9) && near(lo[2], 0, 1e-9) && near(hi[2], 4, 1e-9));
      CHECK_ERROR(tp_scene_obstacle_mesh(scene, 1, vertices, nv - 1, &nv2, triangles, nt, &nt2),
                  TP_ERR_BUFFER_TOO_SMALL, "tp_scene_obstacle_mesh", "vertices_xyz", NULL);
      CHECK_ERROR(tp_scene_obstacle_mesh(scene, 1, vertices, nv, &nv2, triangles, nt - 1, &nt2),
                  TP_ERR_BUFFER_TOO_SMALL, "tp_scene_obstacle_mesh", "triangles", NULL);
      CHECK_ERROR(tp_scene_obstacle_mesh(scene, 1, NULL, nv, &nv2, triangles, nt, &nt2),
                  TP_ERR_NULL_POINTER, "tp_scene_obstacle_mesh", "vertices_xyz", NULL);
      CHECK_ERROR(tp_scene_obstacle_mesh(scene, 1, vertices, nv, &nv2, NULL, nt, &nt2),
                  TP_ERR_NULL_POINTER, "tp_scene_obstacle_mesh", "triangles", NULL);
    }
    free(vertices);
    free(triangles);
    CHECK_ERROR(tp_scene_obstacle_mesh(scene, 2, NULL, 0, &nv, NULL, 0, &nt),
                TP_ERR_INVALID_ARGUMENT, "tp_scene_obstacle_mesh", "index 2", "out of range");
    CHECK_ERROR(tp_scene_obstacle_mesh(scene, (size_t)-1, NULL, 0, &nv, NULL, 0, &nt),
                TP_ERR_INVALID_ARGUMENT, "tp_scene_obstacle_mesh", "out of range", NULL);
    CHECK_ERROR(tp_scene_obstacle_mesh(NULL, 0, NULL, 0, &nv, NULL, 0, &nt), TP_ERR_NULL_POINTER,
                "tp_scene_obstacle_mesh", "scene", NULL);
  }
}

static void test_with_margin(const tp_scene* scene) {
  tp_scene* grown = DUMMY(tp_scene);
  tp_scene_info base, info;
  /* valid in the base scene, 10 cm before the bulkhead at x = 0 */
  const double near_wall[6] = {-0.1, 0, 1.9, kPi / 2, 0.7, 0};
  int rule = -1;

  CHECK(tp_scene_get_info(scene, &base) == TP_OK);
  CHECK(tp_scene_with_margin(scene, 0.05, &grown) == TP_OK && grown != NULL);
  if (grown != NULL && grown != DUMMY(tp_scene)) {
    char name[16];
    CHECK(tp_scene_get_info(grown, &info) == TP_OK);
    CHECK(near(info.body.uav_radius, base.body.uav_radius + 0.05, 1e-15));
    CHECK(near(info.body.horizontal_offset, base.body.horizontal_offset + 0.05, 1e-15));
    CHECK(near(info.body.vertical_margin, base.body.vertical_margin + 0.05, 1e-15));
    CHECK(info.body.thickness >= base.body.thickness + 0.05);
    CHECK(info.rope_length == base.rope_length && info.obstacle_count == base.obstacle_count);
    CHECK(memcmp(info.start, base.start, sizeof info.start) == 0);
    CHECK(tp_scene_name(grown, name, sizeof name, NULL) == TP_OK && strcmp(name, "tunnel") == 0);
    CHECK(tp_scene_check(scene, near_wall, &rule) == TP_OK && rule == TP_RULE_VALID);
    CHECK(tp_scene_check(grown, near_wall, &rule) == TP_OK && rule == TP_RULE_COLLISION);
    tp_scene_free(grown);
  }
  /* margin 0 is the same scene */
  grown = NULL;
  CHECK(tp_scene_with_margin(scene, 0.0, &grown) == TP_OK && grown != NULL);
  CHECK(tp_scene_check(grown, near_wall, &rule) == TP_OK && rule == TP_RULE_VALID);
  tp_scene_free(grown);

  grown = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_with_margin(scene, -0.01, &grown), TP_ERR_INVALID_ARGUMENT,
              "tp_scene_with_margin", "margin", NULL);
  CHECK(grown == NULL);
  CHECK_ERROR(tp_scene_with_margin(scene, NAN, &grown), TP_ERR_INVALID_ARGUMENT,
              "tp_scene_with_margin", "margin", NULL);
  CHECK_ERROR(tp_scene_with_margin(scene, INFINITY, &grown), TP_ERR_INVALID_ARGUMENT,
              "tp_scene_with_margin", "margin", NULL);
  CHECK_ERROR(tp_scene_with_margin(NULL, 0.05, &grown), TP_ERR_NULL_POINTER, "tp_scene_with_margin",
              "scene", NULL);
  CHECK_ERROR(tp_scene_with_margin(scene, 0.05, NULL), TP_ERR_NULL_POINTER, "tp_scene_with_margin",
              "out", NULL);
}

/* ---- planning -------------------------------------------------------------------------------- */

static void test_plan_options(const tp_scene* scene) {
  tp_plan_options opts;
  tp_path* path;

  memset(&opts, 0xAB, sizeof opts);
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  CHECK(opts.version == TP_PLAN_OPTIONS_VERSION);
  CHECK(opts.algorithm != NULL && strcmp(opts.algorithm, "rrt") == 0);
  CHECK(opts.time_limit == 10 && opts.seed == 1 && opts.simplify == 1 &&
        opts.motion_resolution == 0.01 && opts.simplify_time == 1 && opts.override_endpoints == 0);

  CHECK(opts.cancel == NULL);
  CHECK(opts.threads == 1);
  CHECK_ERROR(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION + 1), TP_ERR_VERSION,
              "tp_plan_options_init", "version 4", "expected 1 to 3");
  CHECK_ERROR(tp_plan_options_init(&opts, 0), TP_ERR_VERSION, "tp_plan_options_init", "version 0",
              NULL);
  CHECK_ERROR(tp_plan_options_init(NULL, TP_PLAN_OPTIONS_VERSION), TP_ERR_NULL_POINTER,
              "tp_plan_options_init", "opts", NULL);

  /* the scenario's settings */
  memset(&opts, 0, sizeof opts);
  opts.version = TP_PLAN_OPTIONS_VERSION;
  CHECK(tp_scene_plan_options(scene, &opts) == TP_OK);
  CHECK(opts.algorithm != NULL && strcmp(opts.algorithm, "rrt") == 0 && opts.time_limit == 10 &&
        opts.seed == 1 && opts.simplify == 1);
  opts.version = 7;
  CHECK_ERROR(tp_scene_plan_options(scene, &opts), TP_ERR_VERSION, "tp_scene_plan_options",
              "version 7", NULL);
  CHECK_ERROR(tp_scene_plan_options(NULL, &opts), TP_ERR_NULL_POINTER, "tp_scene_plan_options",
              "scene", NULL);
  CHECK_ERROR(tp_scene_plan_options(scene, NULL), TP_ERR_NULL_POINTER, "tp_scene_plan_options",
              "opts", NULL);

  /* bad options to tp_plan: nothing is planned, *out_path is NULL */
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.algorithm = "no_such_planner";
  path = DUMMY(tp_path);
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_INVALID_ARGUMENT, "tp_plan", "no_such_planner",
              "rrtconnect");
  CHECK(path == NULL);
  opts.algorithm = NULL;
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_NULL_POINTER, "tp_plan", "algorithm", NULL);
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.time_limit = -1;
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_INVALID_ARGUMENT, "tp_plan", "time", NULL);
  opts.time_limit = NAN;
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_INVALID_ARGUMENT, "tp_plan", "time", NULL);
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.motion_resolution = 0;
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_INVALID_ARGUMENT, "tp_plan", "resolution", NULL);
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.override_endpoints = 1;
  memcpy(opts.start, (const double[6]){-1, 1.2, 1.9, NAN, 0.7, 0}, sizeof opts.start);
  memcpy(opts.goal, (const double[6]){3, -1.2, 0.8, 1.5, 0.7, 0}, sizeof opts.goal);
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_INVALID_ARGUMENT, "tp_plan", "start[3]",
              "not finite");
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.version = 4;
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_VERSION, "tp_plan", "version 4", NULL);
  CHECK_ERROR(tp_plan(NULL, NULL, &path), TP_ERR_NULL_POINTER, "tp_plan", "scene", NULL);
  CHECK_ERROR(tp_plan(scene, NULL, NULL), TP_ERR_NULL_POINTER, "tp_plan", "out_path", NULL);
  CHECK(path == NULL);

  /* status strings */
  {
    int s, t;
    for (s = TP_PLAN_SOLVED; s <= TP_PLAN_INVALID_GOAL; ++s) {
      const char* text = tp_plan_status_string(s);
      CHECK(text != NULL && text[0] != '\0' && strcmp(text, "unknown") != 0);
      for (t = 0; t < s; ++t) CHECK(strcmp(text, tp_plan_status_string(t)) != 0);
    }
    CHECK(strcmp(tp_plan_status_string(-1), "unknown") == 0);
    CHECK(strcmp(tp_plan_status_string(5), "unknown") == 0);
  }
}

/* Whether two paths hold the same outcome, waypoints and validity checks. */
static int same_path(const tp_path* a, const tp_path* b) {
  int status_a = -1, status_b = -2, same = 0;
  size_t na = 0, nb = 0;
  tp_plan_stats sa, sb;
  double *fa = NULL, *fb = NULL;
  if (tp_path_outcome(a, &status_a, NULL) != TP_OK ||
      tp_path_outcome(b, &status_b, NULL) != TP_OK || tp_path_stats(a, &sa) != TP_OK ||
      tp_path_stats(b, &sb) != TP_OK) {
    return 0;
  }
  tp_path_formation(a, NULL, 0, &na);
  tp_path_formation(b, NULL, 0, &nb);
  if (status_a != status_b || na != nb || sa.validity_checks != sb.validity_checks) return 0;
  if (na == 0) return 1;
  fa = (double*)malloc(sizeof(double) * 6 * na);
  fb = (double*)malloc(sizeof(double) * 6 * nb);
  if (fa != NULL && fb != NULL && tp_path_formation(a, fa, na, NULL) == TP_OK &&
      tp_path_formation(b, fb, nb, NULL) == TP_OK) {
    same = memcmp(fa, fb, sizeof(double) * 6 * na) == 0;
  }
  free(fa);
  free(fb);
  return same;
}

/* NULL options are the scenario's, with or without a (here unspent) budget: a scratch scenario
 * in open space whose planner settings no run reaches on the clock. */
static void test_plan_null_options(void) {
  const char* yaml = "/tmp/tetherplan_test_capi_plan_open.yaml";
  char text[2048];
  tp_scene* scene = NULL;
  tp_plan_options opts;
  tp_path *a = NULL, *b = NULL, *c = NULL;
  int status = -1;
  scenario_text(text, sizeof text, "1.2",
                "planner: {time_limit_s: 60, simplify_time_s: 60, seed: 4}\n");
  CHECK(write_file(yaml, text));
  CHECK(tp_scene_load(&scene, yaml) == TP_OK && scene != NULL);
  remove(yaml);
  if (scene == NULL) return;
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_plan_options(scene, &opts) == TP_OK && opts.time_limit == 60 && opts.seed == 4);
  CHECK(tp_plan(scene, NULL, &a) == TP_OK && a != NULL);
  CHECK(tp_plan(scene, &opts, &b) == TP_OK && b != NULL);
  CHECK(tp_plan_with_budget(scene, NULL, 0, &c) == TP_OK && c != NULL);
  if (a != NULL && b != NULL && c != NULL) {
    CHECK(tp_path_outcome(a, &status, NULL) == TP_OK && status == TP_PLAN_SOLVED);
    CHECK(same_path(a, b));
    CHECK(same_path(a, c));
  }
  tp_path_free(a);
  tp_path_free(b);
  tp_path_free(c);
  tp_scene_free(scene);
}

/* The budget ends a search that cannot succeed (the goal sealed in a hollow box) after that many
 * collision queries and one planner iteration, the same way every time. */
static void test_plan_with_budget(void) {
  /* a hollow box around the goal (4, 0, 0): an outward shell and an inward one, 0.2 m apart */
  const double lo[2][3] = {{2.8, -1.2, -1.2}, {3, -1, -1}}, hi[2][3] = {{5.2, 1.2, 1.2}, {5, 1, 1}};
  const int inward[2] = {0, 1};
  const long long budget = 5000;
  tp_scene* scene = load_box_scene("sealed", 2, lo, hi, inward);
  tp_scene_info info;
  tp_plan_options opts;
  tp_plan_stats stats;
  tp_path *a = NULL, *b = NULL, *path = NULL;
  int status = -1, rule = -1;
  if (scene == NULL) return;
  /* the goal is free (in the cavity) but sealed off */
  CHECK(tp_scene_get_info(scene, &info) == TP_OK);
  CHECK(tp_scene_check(scene, info.goal, &rule) == TP_OK && rule == TP_RULE_VALID);
  CHECK(tp_scene_check(scene, info.start, &rule) == TP_OK && rule == TP_RULE_VALID);

  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.algorithm = "prm";
  opts.time_limit = kNeverReachedS;
  opts.simplify = 0;
  CHECK(tp_plan_with_budget(scene, &opts, budget, &a) == TP_OK && a != NULL);
  CHECK(tp_plan_with_budget(scene, &opts, budget, &b) == TP_OK && b != NULL);
  if (a != NULL && b != NULL) {
    size_t count = 99;
    CHECK(tp_path_outcome(a, &status, NULL) == TP_OK && status == TP_PLAN_TIMEOUT);
    CHECK(tp_path_formation(a, NULL, 0, &count) == TP_OK && count == 0);
    CHECK(tp_path_stats(a, &stats) == TP_OK);
    /* prm holds no partial path: every query was the search's */
    CHECK(stats.validity_checks >= budget && stats.validity_checks <= budget + kIterationChecks);
    CHECK(same_path(a, b));
  }
  tp_path_free(a);
  tp_path_free(b);
  /* rrt ends the same way, possibly holding a partial path (then re-checked on top) */
  opts.algorithm = "rrt";
  CHECK(tp_plan_with_budget(scene, &opts, budget, &path) == TP_OK && path != NULL);
  if (path != NULL) {
    CHECK(tp_path_outcome(path, &status, NULL) == TP_OK);
    CHECK(status == TP_PLAN_TIMEOUT || status == TP_PLAN_APPROXIMATE);
    CHECK(tp_path_stats(path, &stats) == TP_OK && stats.validity_checks >= budget);
  }
  tp_path_free(path);

  /* errors: nothing is planned, *out_path is NULL */
  path = DUMMY(tp_path);
  CHECK_ERROR(tp_plan_with_budget(scene, &opts, -1, &path), TP_ERR_INVALID_ARGUMENT,
              "tp_plan_with_budget", "max_checks", "-1");
  CHECK(path == NULL);
  opts.version = 4;
  CHECK_ERROR(tp_plan_with_budget(scene, &opts, budget, &path), TP_ERR_VERSION,
              "tp_plan_with_budget", "version 4", NULL);
  CHECK_ERROR(tp_plan_with_budget(NULL, NULL, budget, &path), TP_ERR_NULL_POINTER,
              "tp_plan_with_budget", "scene", NULL);
  CHECK_ERROR(tp_plan_with_budget(scene, NULL, budget, NULL), TP_ERR_NULL_POINTER,
              "tp_plan_with_budget", "out_path", NULL);
  CHECK(path == NULL);
  tp_scene_free(scene);
}

/* Invalid endpoints are outcomes: TP_OK, a path with the status and the rule broken. */
/* The formation of `path` into out[capacity][6]; the waypoint count. */
static size_t formation_of(const tp_path* path, double* out, size_t capacity) {
  size_t count = 0;
  CHECK(tp_path_formation(path, out, capacity, &count) == TP_OK);
  return count;
}

/* threads = 2 races the searches of seeds 7 and 8: the same path on every run, and the path
 * the winner's seed gives alone. */
static void test_plan_threads(const tp_scene* scene) {
  enum { kMax = 256 };
  static double raced[2][kMax * 6], alone[kMax * 6];
  tp_plan_options opts;
  tp_path* path = NULL;
  uint32_t seeds[2] = {0, 0};
  size_t counts[2] = {0, 0}, count = 0;
  int run;
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.time_limit = kNeverReachedS;
  opts.simplify_time = kNeverReachedS;
  opts.seed = 7;
  opts.threads = 2;
  for (run = 0; run < 2; ++run) {
    path = NULL;
    CHECK(tp_plan_with_budget(scene, &opts, kCheckBudget, &path) == TP_OK && path != NULL);
    if (path == NULL) return;
    CHECK(tp_path_seed(path, &seeds[run]) == TP_OK);
    counts[run] = formation_of(path, raced[run], kMax);
    tp_path_free(path);
  }
  CHECK(seeds[0] == 7 || seeds[0] == 8);
  CHECK(seeds[1] == seeds[0]);
  CHECK(counts[0] >= 2 && counts[0] == counts[1]);
  CHECK(memcmp(raced[0], raced[1], counts[0] * 6 * sizeof(double)) == 0);
  opts.threads = 1;
  opts.seed = seeds[0];
  path = NULL;
  CHECK(tp_plan_with_budget(scene, &opts, kCheckBudget, &path) == TP_OK && path != NULL);
  if (path == NULL) return;
  count = formation_of(path, alone, kMax);
  CHECK(count == counts[0] && memcmp(alone, raced[0], count * 6 * sizeof(double)) == 0);
  tp_path_free(path);
  opts.threads = -1;
  path = DUMMY(tp_path);
  CHECK_ERROR(tp_plan(scene, &opts, &path), TP_ERR_INVALID_ARGUMENT, "tp_plan", "threads", "-1");
  CHECK(path == NULL);
  CHECK_ERROR(tp_path_seed(NULL, &seeds[0]), TP_ERR_NULL_POINTER, "tp_path_seed", "path", NULL);
}

static void test_invalid_endpoints(const tp_scene* scene, tp_path** out_unsolved) {
  tp_plan_options opts;
  tp_scene_info info;
  tp_path* path = NULL;
  int status = -1, rule = -1;
  size_t count = 99;

  CHECK(tp_scene_get_info(scene, &info) == TP_OK);
  CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
  opts.override_endpoints = 1;
  memcpy(opts.start, info.start, sizeof opts.start);
  memcpy(opts.goal, info.goal, sizeof opts.goal);
  opts.start[0] = 10; /* out of bounds */
  CHECK(tp_plan(scene, &opts, &path) == TP_OK && path != NULL);
  CHECK(tp_path_outcome(path, &status, &rule) == TP_OK);
  CHECK(status == TP_PLAN_INVALID_START && rule == TP_RULE_OUT_OF_BOUNDS);
  CHECK(tp_path_outcome(path, &status, NULL) == TP_OK && status == TP_PLAN_INVALID_START);
  CHECK(tp_path_formation(path, NULL, 0, &count) == TP_OK && count == 0);
  tp_path_free(path);

  path = NULL;
  memcpy(opts.start, info.start, sizeof opts.start);
  opts.goal[4] = 1.15; /* distance above max */
  CHECK(tp_plan(scene, &opts, &path) == TP_OK && path != NULL);
  CHECK(tp_path_outcome(path, &status, &rule) == TP_OK);
  CHECK(status == TP_PLAN_INVALID_GOAL && rule == TP_RULE_DISTANCE_ABOVE_MAX);
  *out_unsolved = path;

  CHECK_ERROR(tp_path_outcome(NULL, &status, &rule), TP_ERR_NULL_POINTER, "tp_path_outcome", "path",
              NULL);
  CHECK_ERROR(tp_path_outcome(path, NULL, &rule), TP_ERR_NULL_POINTER, "tp_path_outcome",
              "out_status", NULL);
}

static double distance3(const double* a, const double* b) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

/* A real plan: solved, a consistent path, stats, JSON. */
static void test_solved_path(const tp_scene* scene, const tp_path* path) {
  tp_scene_info info;
  tp_plan_stats stats;
  int status = -1, rule = -1;
  size_t count = 0, count1 = 0, count2 = 0, i, j;
  double *formation = NULL, *uav1 = NULL, *uav2 = NULL;

  CHECK(tp_scene_get_info(scene, &info) == TP_OK);
  CHECK(tp_path_outcome(path, &status, &rule) == TP_OK);
  CHECK(status == TP_PLAN_SOLVED && rule == TP_RULE_VALID);

  CHECK_ERROR(tp_path_formation(path, NULL, 0, &count), TP_ERR_BUFFER_TOO_SMALL,
              "tp_path_formation", "needed", NULL);
  CHECK(count >= 2);
  if (count < 2) return;
  formation = (double*)malloc(sizeof(double) * 6 * (count + 1));
  uav1 = (double*)malloc(sizeof(double) * 3 * (count + 1));
  uav2 = (double*)malloc(sizeof(double) * 3 * (count + 1));
  CHECK(formation != NULL && uav1 != NULL && uav2 != NULL);
  if (formation == NULL || uav1 == NULL || uav2 == NULL) goto done;
  for (i = 0; i < 6 * (count + 1); ++i) formation[i] = -7;
  CHECK_ERROR(tp_path_formation(path, formation, count - 1, &count1), TP_ERR_BUFFER_TOO_SMALL,
              "tp_path_formation", "out", "needed");
  CHECK(count1 == count && formation[0] == -7);
  CHECK(tp_path_formation(path, formation, count + 1, &count1) == TP_OK && count1 == count);
  CHECK(formation[6 * count] == -7);
  CHECK(tp_path_formation(path, formation, count, NULL) == TP_OK);
  CHECK_ERROR(tp_path_formation(path, NULL, count, &count1), TP_ERR_NULL_POINTER,
              "tp_path_formation", "out", "NULL");
  CHECK_ERROR(tp_path_formation(NULL, formation, count, &count1), TP_ERR_NULL_POINTER,
              "tp_path_formation", "path", NULL);
  /* from exactly the start to exactly the goal, every waypoint valid */
  CHECK(memcmp(formation, info.start, sizeof info.start) == 0);
  CHECK(memcmp(formation + 6 * (count - 1), info.goal, sizeof info.goal) == 0);
  {
    int* rules = (int*)malloc(sizeof(int) * count);
    int all_valid = rules != NULL;
    if (rules != NULL) {
      CHECK(tp_scene_check_many(scene, formation, count, rules) == TP_OK);
      for (i = 0; i < count; ++i) all_valid &= rules[i] == TP_RULE_VALID;
    }
    CHECK(all_valid);
    free(rules);
  }

  /* the UAV waypoints are the decomposition of the formation */
  CHECK_ERROR(tp_path_uav(path, 1, NULL, 0, &count1), TP_ERR_BUFFER_TOO_SMALL, "tp_path_uav",
              "needed", NULL);
  CHECK(count1 == count);
  CHECK(tp_path_uav(path, 1, uav1, count, &count1) == TP_OK && count1 == count);
  CHECK(tp_path_uav(path, 2, uav2, count, &count2) == TP_OK && count2 == count);
  {
    int consistent = 1;
    for (i = 0; i < count; ++i) {
      double p1[3], p2[3];
      CHECK(tp_formation_decompose(formation + 6 * i, p1, p2) == TP_OK);
      for (j = 0; j < 3; ++j) {
        consistent &= near(uav1[3 * i + j], p1[j], 1e-12) && near(uav2[3 * i + j], p2[j], 1e-12);
      }
    }
    CHECK(consistent);
  }
  count1 = 77;
  CHECK_ERROR(tp_path_uav(path, 3, uav1, count, &count1), TP_ERR_INVALID_ARGUMENT, "tp_path_uav",
              "uav", "got 3");
  CHECK_ERROR(tp_path_uav(path, 0, uav1, count, &count1), TP_ERR_INVALID_ARGUMENT, "tp_path_uav",
              "uav", "got 0");
  CHECK(count1 == 77);
  CHECK_ERROR(tp_path_uav(NULL, 1, uav1, count, &count1), TP_ERR_NULL_POINTER, "tp_path_uav",
              "path", NULL);

  /* stats */
  memset(&stats, 0, sizeof stats);
  CHECK(tp_path_stats(path, &stats) == TP_OK);
  CHECK(stats.planning_time > 0);
  CHECK(stats.validity_checks > 0);
  CHECK(stats.raw_waypoints >= 2);
  CHECK(stats.simplification_reverted == 0 || stats.simplification_reverted == 1);
  {
    double length1 = 0, length2 = 0;
    for (i = 1; i < count; ++i) {
      length1 += distance3(uav1 + 3 * i, uav1 + 3 * (i - 1));
      length2 += distance3(uav2 + 3 * i, uav2 + 3 * (i - 1));
    }
    CHECK(stats.uav1_length >= length1 * (1 - 1e-9) && stats.uav1_length > 0);
    CHECK(stats.uav2_length >= length2 * (1 - 1e-9) && stats.uav2_length > 0);
    CHECK(stats.uav1_length >= distance3(uav1, uav1 + 3 * (count - 1)));
  }
  CHECK_ERROR(tp_path_stats(path, NULL), TP_ERR_NULL_POINTER, "tp_path_stats", "out", NULL);
  CHECK_ERROR(tp_path_stats(NULL, &stats), TP_ERR_NULL_POINTER, "tp_path_stats", "path", NULL);

  /* JSON */
  {
    const char* good = "/tmp/tetherplan_test_capi_plan_path.json";
    const char* bad = "/tmp/tetherplan_test_capi_plan_no_such_dir/sub/path.json";
    char line[256];
    remove(good);
    CHECK(tp_path_save_json(path, good) == TP_OK);
    CHECK(first_line(good, line, sizeof line) && line[0] == '{');
    {
      FILE* f = fopen(good, "rb");
      char text[4096];
      size_t n = f != NULL ? fread(text, 1, sizeof text - 1, f) : 0;
      if (f != NULL) fclose(f);
      text[n] = '\0';
      CHECK(strstr(text, "\"tunnel\"") != NULL && strstr(text, "solved") != NULL);
    }
    remove(good);
    CHECK_ERROR(tp_path_save_json(path, bad), TP_ERR_IO, "tp_path_save_json",
                "tetherplan_test_capi_plan_no_such_dir", NULL);
    CHECK(!file_exists(bad));
    CHECK_ERROR(tp_path_save_json(path, "/tmp"), TP_ERR_IO, "tp_path_save_json", NULL, NULL);
    CHECK_ERROR(tp_path_save_json(path, NULL), TP_ERR_NULL_POINTER, "tp_path_save_json", "file",
                NULL);
    CHECK_ERROR(tp_path_save_json(NULL, good), TP_ERR_NULL_POINTER, "tp_path_save_json", "path",
                NULL);
    CHECK(!file_exists(good));
  }
done:
  free(formation);
  free(uav1);
  free(uav2);
}

/* A path from waypoints: the solved path's waypoints give it back, re-checked in the real scene;
 * waypoints that break a rule are refused naming where. */
static void test_path_from_formation(const tp_scene* scene, const tp_path* solved) {
  tp_scene_info info;
  tp_plan_stats want, got;
  tp_path* path = NULL;
  size_t count = 0, count2 = 0;
  double *formation = NULL, *again = NULL;
  int status = -1;

  CHECK(tp_scene_get_info(scene, &info) == TP_OK);
  CHECK(tp_path_formation(solved, NULL, 0, &count) == TP_ERR_BUFFER_TOO_SMALL && count >= 2);
  formation = (double*)malloc(sizeof(double) * 6 * count);
  again = (double*)malloc(sizeof(double) * 6 * count);
  CHECK(formation != NULL && again != NULL);
  if (formation == NULL || again == NULL || count < 2) goto done;
  CHECK(tp_path_formation(solved, formation, count, NULL) == TP_OK);

  CHECK(tp_path_from_formation(scene, formation, count, 0.01, &path) == TP_OK && path != NULL);
  if (path != NULL) {
    CHECK(tp_path_outcome(path, &status, NULL) == TP_OK && status == TP_PLAN_SOLVED);
    CHECK(tp_path_formation(path, again, count, &count2) == TP_OK && count2 == count);
    CHECK(memcmp(formation, again, sizeof(double) * 6 * count) == 0);
    /* the same dense samples as the planner's re-check: the same lengths */
    CHECK(tp_path_stats(solved, &want) == TP_OK && tp_path_stats(path, &got) == TP_OK);
    CHECK(got.uav1_length == want.uav1_length && got.uav2_length == want.uav2_length);
    CHECK(got.raw_waypoints == (int)count && got.validity_checks > 0);
  }
  tp_path_free(path);

  /* straight from start to goal: through the bulkhead */
  memcpy(again, info.start, sizeof info.start);
  memcpy(again + 6, info.goal, sizeof info.goal);
  path = DUMMY(tp_path);
  CHECK_ERROR(tp_path_from_formation(scene, again, 2, 0.01, &path), TP_ERR_INVALID_ARGUMENT,
              "tp_path_from_formation", "segment 0 (waypoints 0-1)",
              tp_state_rule_string(TP_RULE_COLLISION));
  CHECK(path == NULL);
  again[0] = 10; /* out of bounds */
  CHECK_ERROR(tp_path_from_formation(scene, again, 2, 0.01, &path), TP_ERR_INVALID_ARGUMENT,
              "tp_path_from_formation", "waypoint 0", tp_state_rule_string(TP_RULE_OUT_OF_BOUNDS));
  CHECK_ERROR(tp_path_from_formation(scene, formation, 1, 0.01, &path), TP_ERR_INVALID_ARGUMENT,
              "tp_path_from_formation", "at least 2", "got 1");
  CHECK_ERROR(tp_path_from_formation(scene, formation, count, 0, &path), TP_ERR_INVALID_ARGUMENT,
              "tp_path_from_formation", "resolution", NULL);
  again[0] = NAN;
  CHECK_ERROR(tp_path_from_formation(scene, again, 2, 0.01, &path), TP_ERR_INVALID_ARGUMENT,
              "tp_path_from_formation", "formation[0]", "not finite");
  CHECK_ERROR(tp_path_from_formation(scene, NULL, 2, 0.01, &path), TP_ERR_NULL_POINTER,
              "tp_path_from_formation", "formation", NULL);
  CHECK_ERROR(tp_path_from_formation(NULL, formation, count, 0.01, &path), TP_ERR_NULL_POINTER,
              "tp_path_from_formation", "scene", NULL);
  CHECK_ERROR(tp_path_from_formation(scene, formation, count, 0.01, NULL), TP_ERR_NULL_POINTER,
              "tp_path_from_formation", "out_path", NULL);
  CHECK(path == NULL);
done:
  free(formation);
  free(again);
}

/* ---- trajectories ---------------------------------------------------------------------------- */

static void test_trajectory(void) {
  const double waypoints[3 * 3] = {0, 0, 1, 1, 0.5, 1.2, 2, -0.5, 1.0};
  const double durations[2] = {1.0, 2.0};
  tp_trajectory* trajectory = NULL;
  double value = 0, out[3 * 8], times[8];
  size_t count = 0, i;
  int d;

  CHECK(tp_trajectory_create(&trajectory, waypoints, 3, durations) == TP_OK && trajectory != NULL);
  if (trajectory == NULL) return;
  CHECK(tp_trajectory_duration(trajectory, &value) == TP_OK && near(value, 3.0, 1e-15));
  {
    double got[3] = {-7, -7, -7};
    CHECK_ERROR(tp_trajectory_durations(trajectory, NULL, 0, &count), TP_ERR_BUFFER_TOO_SMALL,
                "tp_trajectory_durations", "needed", NULL);
    CHECK(count == 2);
    CHECK_ERROR(tp_trajectory_durations(trajectory, got, 1, &count), TP_ERR_BUFFER_TOO_SMALL,
                "tp_trajectory_durations", NULL, NULL);
    CHECK(got[0] == -7);
    CHECK(tp_trajectory_durations(trajectory, got, 3, &count) == TP_OK && count == 2);
    CHECK(got[0] == 1.0 && got[1] == 2.0 && got[2] == -7);
  }
  /* through the waypoints at the knots */
  times[0] = 0;
  times[1] = 1;
  times[2] = 3;
  CHECK(tp_trajectory_evaluate(trajectory, times, 3, 0, out) == TP_OK);
  for (i = 0; i < 9; ++i) CHECK(near(out[i], waypoints[i], 1e-9));
  /* at rest at both ends: derivatives 1..3 */
  for (d = 1; d <= 3; ++d) {
    times[0] = 0;
    times[1] = 3;
    CHECK(tp_trajectory_evaluate(trajectory, times, 2, d, out) == TP_OK);
    for (i = 0; i < 6; ++i) CHECK(near(out[i], 0, 1e-8));
  }
  /* moving in between; continuous through the interior knot up to derivative 6 */
  times[0] = 0.5;
  CHECK(tp_trajectory_evaluate(trajectory, times, 1, 1, out) == TP_OK);
  CHECK(fabs(out[0]) + fabs(out[1]) + fabs(out[2]) > 0.1);
  for (d = 0; d <= 6; ++d) {
    double scale = pow(10.0, d);
    times[0] = 1 - 1e-7;
    times[1] = 1 + 1e-7;
    CHECK(tp_trajectory_evaluate(trajectory, times, 2, d, out) == TP_OK);
    for (i = 0; i < 3; ++i) CHECK(near(out[i], out[3 + i], 1e-4 * scale));
  }
  /* clamped to [0, duration] */
  {
    double inside[6], outside[6];
    times[0] = 0;
    times[1] = 3;
    CHECK(tp_trajectory_evaluate(trajectory, times, 2, 0, inside) == TP_OK);
    times[0] = -5;
    times[1] = 100;
    CHECK(tp_trajectory_evaluate(trajectory, times, 2, 0, outside) == TP_OK);
    CHECK(memcmp(inside, outside, sizeof inside) == 0);
  }
  CHECK(tp_trajectory_evaluate(trajectory, times, 0, 0, out) == TP_OK); /* n = 0 */
  CHECK(tp_trajectory_evaluate(trajectory, times, 1, 7, out) == TP_OK);

  /* invalid inputs */
  for (i = 0; i < 3; ++i) out[i] = -7;
  times[0] = 0.5;
  CHECK_ERROR(tp_trajectory_evaluate(trajectory, times, 1, 9, out), TP_ERR_INVALID_ARGUMENT,
              "tp_trajectory_evaluate", "derivative", "9");
  CHECK_ERROR(tp_trajectory_evaluate(trajectory, times, 1, 8, out), TP_ERR_INVALID_ARGUMENT,
              "tp_trajectory_evaluate", "derivative", "8");
  CHECK_ERROR(tp_trajectory_evaluate(trajectory, times, 1, -1, out), TP_ERR_INVALID_ARGUMENT,
              "tp_trajectory_evaluate", "derivative", NULL);
  times[0] = NAN;
  CHECK_ERROR(tp_trajectory_evaluate(trajectory, times, 1, 0, out), TP_ERR_INVALID_ARGUMENT,
              "tp_trajectory_evaluate", "times[0]", "not finite");
  CHECK(out[0] == -7);
  CHECK_ERROR(tp_trajectory_evaluate(trajectory, NULL, 1, 0, out), TP_ERR_NULL_POINTER,
              "tp_trajectory_evaluate", "times", NULL);
  CHECK_ERROR(tp_trajectory_evaluate(trajectory, times, 1, 0, NULL), TP_ERR_NULL_POINTER,
              "tp_trajectory_evaluate", "out", NULL);
  CHECK_ERROR(tp_trajectory_evaluate(NULL, times, 1, 0, out), TP_ERR_NULL_POINTER,
              "tp_trajectory_evaluate", "trajectory", NULL);
  CHECK_ERROR(tp_trajectory_duration(NULL, &value), TP_ERR_NULL_POINTER, "tp_trajectory_duration",
              "trajectory", NULL);
  CHECK_ERROR(tp_trajectory_duration(trajectory, NULL), TP_ERR_NULL_POINTER,
              "tp_trajectory_duration", "out_duration", NULL);
  CHECK_ERROR(tp_trajectory_durations(NULL, NULL, 0, &count), TP_ERR_NULL_POINTER,
              "tp_trajectory_durations", "trajectory", NULL);
  tp_trajectory_free(trajectory);
  tp_trajectory_free(NULL);

  {
    tp_trajectory* t = DUMMY(tp_trajectory);
    double bad[9];
    double zero[2] = {1.0, 0.0}, negative[2] = {-1.0, 1.0}, nan_duration[2] = {1.0, NAN};
    CHECK_ERROR(tp_trajectory_create(&t, waypoints, 1, durations), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_create", "at least 2", "got 1");
    CHECK(t == NULL);
    CHECK_ERROR(tp_trajectory_create(&t, waypoints, 0, durations), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_create", "at least 2", "got 0");
    memcpy(bad, waypoints, sizeof bad);
    bad[4] = NAN;
    CHECK_ERROR(tp_trajectory_create(&t, bad, 3, durations), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_create", "waypoints[4]", "not finite");
    bad[4] = INFINITY;
    CHECK_ERROR(tp_trajectory_create(&t, bad, 3, durations), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_create", "waypoints[4]", "not finite");
    CHECK_ERROR(tp_trajectory_create(&t, waypoints, 3, zero), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_create", "duration", NULL);
    CHECK_ERROR(tp_trajectory_create(&t, waypoints, 3, negative), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_create", "duration", NULL);
    CHECK_ERROR(tp_trajectory_create(&t, waypoints, 3, nan_duration), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_create", "duration", NULL);
    CHECK(t == NULL);
    CHECK_ERROR(tp_trajectory_create(&t, NULL, 3, durations), TP_ERR_NULL_POINTER,
                "tp_trajectory_create", "waypoints", NULL);
    CHECK_ERROR(tp_trajectory_create(&t, waypoints, 3, NULL), TP_ERR_NULL_POINTER,
                "tp_trajectory_create", "durations", NULL);
    CHECK_ERROR(tp_trajectory_create(NULL, waypoints, 3, durations), TP_ERR_NULL_POINTER,
                "tp_trajectory_create", "out", NULL);
  }
}

/* Derivative `d` of c[0] + c[1] τ + … + c[7] τ^7 at τ by Horner's rule on the differentiated
 * coefficients. */
static double horner(const double* c, double tau, int d) {
  double value = 0;
  int i, k;
  for (i = 7; i >= d; --i) {
    double factor = 1;
    for (k = 0; k < d; ++k) factor *= (double)(i - k);
    value = value * tau + factor * c[i];
  }
  return value;
}

/* tp_trajectory_pieces: the size answer, the layout (durations first, as
 * tp_trajectory_durations) and the coefficients, which reproduce tp_trajectory_evaluate in each
 * piece's local time for derivatives 0..3. */
static void test_trajectory_pieces(void) {
  enum { kN = 4, kPieces = kN - 1, kSamples = 97 };
  const double waypoints[3 * kN] = {0, 0, 1, 1, 0.5, 1.2, 2, -0.5, 1.0, 2.5, 1.5, 0.4};
  const double durations[kPieces] = {1.0, 2.5, 0.75};
  double pieces[(kPieces + 1) * TP_TRAJECTORY_PIECE_COLUMNS], got[3], start = 0, worst[4] = {0};
  tp_trajectory* trajectory = NULL;
  size_t count = 0, k;
  int d, j, axis;

  CHECK(tp_trajectory_create(&trajectory, waypoints, kN, durations) == TP_OK);
  if (trajectory == NULL) return;
  CHECK_ERROR(tp_trajectory_pieces(trajectory, NULL, 0, &count), TP_ERR_BUFFER_TOO_SMALL,
              "tp_trajectory_pieces", "needed", NULL);
  CHECK(count == kPieces);
  pieces[0] = -7;
  CHECK_ERROR(tp_trajectory_pieces(trajectory, pieces, kPieces - 1, &count),
              TP_ERR_BUFFER_TOO_SMALL, "tp_trajectory_pieces", NULL, NULL);
  CHECK(pieces[0] == -7 && count == kPieces);
  pieces[kPieces * TP_TRAJECTORY_PIECE_COLUMNS] = -7; /* the spare row stays untouched */
  CHECK(tp_trajectory_pieces(trajectory, pieces, kPieces + 1, &count) == TP_OK);
  CHECK(count == kPieces && pieces[kPieces * TP_TRAJECTORY_PIECE_COLUMNS] == -7);
  CHECK_ERROR(tp_trajectory_pieces(NULL, pieces, kPieces, &count), TP_ERR_NULL_POINTER,
              "tp_trajectory_pieces", "trajectory", NULL);
  CHECK_ERROR(tp_trajectory_pieces(trajectory, NULL, kPieces, &count), TP_ERR_NULL_POINTER,
              "tp_trajectory_pieces", "out", NULL);
  for (k = 0; k < kPieces; ++k) {
    const double* row = pieces + k * TP_TRAJECTORY_PIECE_COLUMNS;
    CHECK(row[0] == durations[k]);
    for (axis = 0; axis < 3; ++axis) /* the piece starts at its waypoint */
      CHECK(near(row[1 + 8 * axis], waypoints[3 * k + axis], 1e-9));
    for (j = 0; j < kSamples; ++j) {
      const double tau = row[0] * j / (kSamples - 1), t = start + tau;
      for (d = 0; d <= 3; ++d) {
        CHECK(tp_trajectory_evaluate(trajectory, &t, 1, d, got) == TP_OK);
        for (axis = 0; axis < 3; ++axis) {
          const double error = fabs(horner(row + 1 + 8 * axis, tau, d) - got[axis]);
          if (error > worst[d]) worst[d] = error;
        }
      }
    }
    start += row[0];
  }
  for (d = 0; d <= 3; ++d) CHECK(worst[d] <= 1e-12 * pow(10.0, d));
  tp_trajectory_free(trajectory);
}

/* Two trajectories on one time line, limits respected; the follower's sync lookup. */
static void test_pair_and_sync(void) {
  enum { kN = 4, kSamples = 601 };
  const double w1[kN * 3] = {0, 0, 1, 1.5, 0.2, 1.3, 3.0, 1.0, 1.1, 4.0, 2.5, 1.6};
  double w2[kN * 3];
  const double v_max = 0.8, a_max = 1.5;
  tp_trajectory *t1 = NULL, *t2 = NULL;
  double d1[kN], d2[kN], duration = 0;
  size_t n1 = 0, n2 = 0, i;

  for (i = 0; i < kN; ++i) {
    w2[3 * i] = w1[3 * i] - 0.6;
    w2[3 * i + 1] = w1[3 * i + 1] + 0.1 * (double)i;
    w2[3 * i + 2] = w1[3 * i + 2] - 0.05;
  }
  CHECK(tp_trajectory_pair_create(&t1, &t2, w1, w2, kN, v_max, a_max) == TP_OK);
  CHECK(t1 != NULL && t2 != NULL && t1 != t2);
  if (t1 == NULL || t2 == NULL) return;
  CHECK(tp_trajectory_durations(t1, d1, kN, &n1) == TP_OK && n1 == kN - 1);
  CHECK(tp_trajectory_durations(t2, d2, kN, &n2) == TP_OK && n2 == kN - 1);
  CHECK(memcmp(d1, d2, sizeof(double) * (kN - 1)) == 0);
  CHECK(tp_trajectory_duration(t1, &duration) == TP_OK && duration > 0);
  {
    static double times[kSamples], v[kSamples * 3], a[kSamples * 3], p[kSamples * 3];
    double vmax_seen = 0, amax_seen = 0;
    double knots[kN];
    int knots_hit = 1;
    tp_trajectory* both[2];
    int u;
    both[0] = t1;
    both[1] = t2;
    for (i = 0; i < kSamples; ++i) times[i] = duration * (double)i / (kSamples - 1);
    for (u = 0; u < 2; ++u) {
      CHECK(tp_trajectory_evaluate(both[u], times, kSamples, 1, v) == TP_OK);
      CHECK(tp_trajectory_evaluate(both[u], times, kSamples, 2, a) == TP_OK);
      for (i = 0; i < kSamples; ++i) {
        const double zero[3] = {0, 0, 0};
        const double vn = distance3(v + 3 * i, zero), an = distance3(a + 3 * i, zero);
        if (vn > vmax_seen) vmax_seen = vn;
        if (an > amax_seen) amax_seen = an;
      }
      knots[0] = 0;
      for (i = 1; i < kN; ++i) knots[i] = knots[i - 1] + d1[i - 1];
      CHECK(tp_trajectory_evaluate(both[u], knots, kN, 0, p) == TP_OK);
      for (i = 0; i < 3 * kN; ++i) knots_hit &= near(p[i], (u == 0 ? w1 : w2)[i], 1e-8);
    }
    CHECK(knots_hit);
    CHECK(vmax_seen <= v_max * (1 + 1e-6));
    CHECK(amax_seen <= a_max * (1 + 1e-6));
    CHECK(vmax_seen > 0.3 * v_max); /* not absurdly slow */
  }

  /* sync: leader(t) gives t back, and the command is follower(t) */
  {
    tp_sync* sync = DUMMY(tp_sync);
    int all_back = 1, all_exact = 1, all_command = 1, k;
    CHECK(tp_sync_create(&sync, t1, t2, 1e-6) == TP_OK && sync != NULL);
    for (k = 0; k <= 40; ++k) {
      const double t = duration * k / 40.0;
      double wp[3], expected[3], found = -1, command[3];
      int exact = -1;
      CHECK(tp_trajectory_evaluate(t1, &t, 1, 0, wp) == TP_OK);
      CHECK(tp_trajectory_evaluate(t2, &t, 1, 0, expected) == TP_OK);
      CHECK(tp_sync_lookup(sync, wp, &found, command, &exact) == TP_OK);
      all_back &= near(found, t, 1e-4);
      all_exact &= exact == 1;
      all_command &= distance3(command, expected) <= 1e-5;
    }
    CHECK(all_back);
    CHECK(all_exact);
    CHECK(all_command);
    {
      double wp[3] = {0, 0, NAN}, found = -1, command[3];
      CHECK_ERROR(tp_sync_lookup(sync, wp, &found, command, NULL), TP_ERR_INVALID_ARGUMENT,
                  "tp_sync_lookup", "leader_waypoint[2]", "not finite");
      CHECK(found == -1);
      wp[2] = 1;
      CHECK(tp_sync_lookup(sync, wp, &found, command, NULL) == TP_OK); /* out_exact may be NULL */
      CHECK_ERROR(tp_sync_lookup(NULL, wp, &found, command, NULL), TP_ERR_NULL_POINTER,
                  "tp_sync_lookup", "sync", NULL);
      CHECK_ERROR(tp_sync_lookup(sync, NULL, &found, command, NULL), TP_ERR_NULL_POINTER,
                  "tp_sync_lookup", "leader_waypoint", NULL);
      CHECK_ERROR(tp_sync_lookup(sync, wp, NULL, command, NULL), TP_ERR_NULL_POINTER,
                  "tp_sync_lookup", "out_time", NULL);
      CHECK_ERROR(tp_sync_lookup(sync, wp, &found, NULL, NULL), TP_ERR_NULL_POINTER,
                  "tp_sync_lookup", "out_command", NULL);
    }
    tp_sync_free(sync);
    tp_sync_free(NULL);
    sync = DUMMY(tp_sync);
    CHECK_ERROR(tp_sync_create(&sync, t1, t2, 0.0), TP_ERR_INVALID_ARGUMENT, "tp_sync_create",
                "tolerance", NULL);
    CHECK(sync == NULL);
    CHECK_ERROR(tp_sync_create(&sync, t1, t2, NAN), TP_ERR_INVALID_ARGUMENT, "tp_sync_create",
                "tolerance", NULL);
    CHECK_ERROR(tp_sync_create(&sync, NULL, t2, 1e-6), TP_ERR_NULL_POINTER, "tp_sync_create",
                "leader", NULL);
    CHECK_ERROR(tp_sync_create(&sync, t1, NULL, 1e-6), TP_ERR_NULL_POINTER, "tp_sync_create",
                "follower", NULL);
    CHECK_ERROR(tp_sync_create(NULL, t1, t2, 1e-6), TP_ERR_NULL_POINTER, "tp_sync_create", "out",
                NULL);
  }
  /* the sync handle owns copies: it outlives the trajectories */
  {
    tp_sync* sync = NULL;
    double t = 0.4 * duration, wp[3], found = -1, command[3];
    CHECK(tp_trajectory_evaluate(t1, &t, 1, 0, wp) == TP_OK);
    CHECK(tp_sync_create(&sync, t1, t2, 1e-6) == TP_OK);
    tp_trajectory_free(t1);
    tp_trajectory_free(t2);
    CHECK(tp_sync_lookup(sync, wp, &found, command, NULL) == TP_OK && near(found, t, 1e-4));
    tp_sync_free(sync);
  }

  /* invalid pair inputs */
  {
    tp_trajectory *a = DUMMY(tp_trajectory), *b = DUMMY(tp_trajectory);
    double bad[kN * 3];
    CHECK_ERROR(tp_trajectory_pair_create(&a, &b, w1, w2, 1, v_max, a_max), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_pair_create", "at least 2", NULL);
    CHECK(a == NULL && b == NULL);
    CHECK_ERROR(tp_trajectory_pair_create(&a, &b, w1, w2, kN, 0.0, a_max), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_pair_create", "v_max", NULL);
    CHECK_ERROR(tp_trajectory_pair_create(&a, &b, w1, w2, kN, v_max, -1.0), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_pair_create", "a_max", NULL);
    CHECK_ERROR(tp_trajectory_pair_create(&a, &b, w1, w2, kN, NAN, a_max), TP_ERR_INVALID_ARGUMENT,
                "tp_trajectory_pair_create", "v_max", NULL);
    memcpy(bad, w2, sizeof bad);
    bad[7] = NAN;
    CHECK_ERROR(tp_trajectory_pair_create(&a, &b, w1, bad, kN, v_max, a_max),
                TP_ERR_INVALID_ARGUMENT, "tp_trajectory_pair_create", "waypoints2[7]",
                "not finite");
    CHECK(a == NULL && b == NULL);
    CHECK_ERROR(tp_trajectory_pair_create(&a, &b, NULL, w2, kN, v_max, a_max), TP_ERR_NULL_POINTER,
                "tp_trajectory_pair_create", "waypoints1", NULL);
    CHECK_ERROR(tp_trajectory_pair_create(NULL, &b, w1, w2, kN, v_max, a_max), TP_ERR_NULL_POINTER,
                "tp_trajectory_pair_create", "out_uav1", NULL);
    CHECK_ERROR(tp_trajectory_pair_create(&a, NULL, w1, w2, kN, v_max, a_max), TP_ERR_NULL_POINTER,
                "tp_trajectory_pair_create", "out_uav2", NULL);
  }
}

/* ---- MPC ------------------------------------------------------------------------------------- */

static void test_mpc(void) {
  tp_mpc_options opts;
  tp_mpc* mpc = DUMMY(tp_mpc);
  tp_mpc_solution solution;
  double x0[8] = {0.5, -0.2, 1.0, 0, 0, 0, 0, 0};
  double* reference;
  int k, n;

  memset(&opts, 0xAB, sizeof opts);
  CHECK(tp_mpc_options_init(&opts, TP_MPC_OPTIONS_VERSION) == TP_OK);
  CHECK(opts.version == TP_MPC_OPTIONS_VERSION && opts.horizon_steps == 40 && opts.step == 0.05);
  CHECK(near(opts.gravity, 9.81, 1e-12));
  CHECK(opts.thrust_max > opts.thrust_min && opts.thrust_max > opts.gravity);
  CHECK(opts.algorithm == TP_MPC_GAUSS_NEWTON);
  {
    tp_mpc_options untouched;
    memset(&untouched, 0xCD, sizeof untouched);
    memcpy(&opts, &untouched, sizeof opts);
    CHECK_ERROR(tp_mpc_options_init(&opts, TP_MPC_OPTIONS_VERSION + 1), TP_ERR_VERSION,
                "tp_mpc_options_init", "version 2", NULL);
    CHECK(memcmp(&opts, &untouched, sizeof opts) == 0);
  }
  CHECK_ERROR(tp_mpc_options_init(NULL, TP_MPC_OPTIONS_VERSION), TP_ERR_NULL_POINTER,
              "tp_mpc_options_init", "opts", NULL);
  CHECK(tp_mpc_options_init(&opts, TP_MPC_OPTIONS_VERSION) == TP_OK);

  CHECK(tp_mpc_create(&mpc, &opts) == TP_OK && mpc != NULL && mpc != DUMMY(tp_mpc));
  if (mpc == NULL || mpc == DUMMY(tp_mpc)) return;
  n = opts.horizon_steps + 1;
  reference = (double*)malloc(sizeof(double) * 8 * (size_t)n);
  CHECK(reference != NULL);
  if (reference != NULL) {
    for (k = 0; k < n; ++k) memcpy(reference + 8 * k, x0, sizeof x0);
    /* hover: thrust g, level attitude */
    memset(&solution, 0, sizeof solution);
    CHECK(tp_mpc_solve(mpc, x0, reference, NULL, &solution) == TP_OK);
    CHECK(near(solution.u0[0], opts.gravity, 1e-3));
    CHECK(near(solution.u0[1], 0, 1e-4) && near(solution.u0[2], 0, 1e-4));
    CHECK(solution.cost >= 0 && solution.cost < 1e-6);
    CHECK(solution.evaluations >= 1);
    /* warm-started again, and after a reset */
    CHECK(tp_mpc_solve(mpc, x0, reference, NULL, &solution) == TP_OK);
    CHECK(near(solution.u0[0], opts.gravity, 1e-3));
    CHECK(tp_mpc_reset(mpc) == TP_OK);
    /* a reference 0.5 m higher: more thrust first */
    for (k = 0; k < n; ++k) reference[8 * k + 2] = x0[2] + 0.5;
    CHECK(tp_mpc_solve(mpc, x0, reference, NULL, &solution) == TP_OK);
    CHECK(solution.u0[0] > opts.gravity + 0.1 && solution.u0[0] <= opts.thrust_max + 1e-9);
    /* with the other UAV given, the separation penalty is on (and far away it changes little) */
    {
      double* other = (double*)malloc(sizeof(double) * 3 * (size_t)n);
      if (other != NULL) {
        for (k = 0; k < n; ++k) {
          other[3 * k] = x0[0] + 0.7;
          other[3 * k + 1] = x0[1];
          other[3 * k + 2] = x0[2];
        }
        CHECK(tp_mpc_solve(mpc, x0, reference, other, &solution) == TP_OK);
        other[5] = NAN;
        CHECK_ERROR(tp_mpc_solve(mpc, x0, reference, other, &solution), TP_ERR_INVALID_ARGUMENT,
                    "tp_mpc_solve", "other_uav[5]", "not finite");
        free(other);
      }
    }
    /* invalid inputs */
    reference[8 * 3 + 4] = NAN;
    CHECK_ERROR(tp_mpc_solve(mpc, x0, reference, NULL, &solution), TP_ERR_INVALID_ARGUMENT,
                "tp_mpc_solve", "reference[28]", "not finite");
    reference[8 * 3 + 4] = 0;
    x0[6] = INFINITY;
    CHECK_ERROR(tp_mpc_solve(mpc, x0, reference, NULL, &solution), TP_ERR_INVALID_ARGUMENT,
                "tp_mpc_solve", "x0[6]", "not finite");
    x0[6] = 0;
    CHECK_ERROR(tp_mpc_solve(mpc, NULL, reference, NULL, &solution), TP_ERR_NULL_POINTER,
                "tp_mpc_solve", "x0", NULL);
    CHECK_ERROR(tp_mpc_solve(mpc, x0, NULL, NULL, &solution), TP_ERR_NULL_POINTER, "tp_mpc_solve",
                "reference", NULL);
    CHECK_ERROR(tp_mpc_solve(mpc, x0, reference, NULL, NULL), TP_ERR_NULL_POINTER, "tp_mpc_solve",
                "out", NULL);
    CHECK_ERROR(tp_mpc_solve(NULL, x0, reference, NULL, &solution), TP_ERR_NULL_POINTER,
                "tp_mpc_solve", "mpc", NULL);
  }
  free(reference);
  tp_mpc_free(mpc);
  tp_mpc_free(NULL);
  CHECK_ERROR(tp_mpc_reset(NULL), TP_ERR_NULL_POINTER, "tp_mpc_reset", "mpc", NULL);

  /* bad options */
  {
    tp_mpc_options bad;
    CHECK(tp_mpc_options_init(&bad, TP_MPC_OPTIONS_VERSION) == TP_OK);
    bad.horizon_steps = 0;
    mpc = DUMMY(tp_mpc);
    CHECK_ERROR(tp_mpc_create(&mpc, &bad), TP_ERR_INVALID_ARGUMENT, "tp_mpc_create",
                "horizon_steps", "[1, 10000]");
    CHECK(mpc == NULL);
    bad.horizon_steps = -3;
    CHECK_ERROR(tp_mpc_create(&mpc, &bad), TP_ERR_INVALID_ARGUMENT, "tp_mpc_create",
                "horizon_steps", NULL);
    CHECK(tp_mpc_options_init(&bad, TP_MPC_OPTIONS_VERSION) == TP_OK);
    bad.step = 0;
    CHECK_ERROR(tp_mpc_create(&mpc, &bad), TP_ERR_INVALID_ARGUMENT, "tp_mpc_create", "step", NULL);
    CHECK(tp_mpc_options_init(&bad, TP_MPC_OPTIONS_VERSION) == TP_OK);
    bad.algorithm = TP_MPC_GAUSS_NEWTON + 1;
    CHECK_ERROR(tp_mpc_create(&mpc, &bad), TP_ERR_INVALID_ARGUMENT, "tp_mpc_create", "algorithm",
                "4");
    CHECK(tp_mpc_options_init(&bad, TP_MPC_OPTIONS_VERSION) == TP_OK);
    bad.state_weight[2] = -1;
    CHECK_ERROR(tp_mpc_create(&mpc, &bad), TP_ERR_INVALID_ARGUMENT, "tp_mpc_create", "state_weight",
                NULL);
    CHECK(tp_mpc_options_init(&bad, TP_MPC_OPTIONS_VERSION) == TP_OK);
    bad.thrust_max = bad.thrust_min;
    CHECK_ERROR(tp_mpc_create(&mpc, &bad), TP_ERR_INVALID_ARGUMENT, "tp_mpc_create", "thrust",
                NULL);
    CHECK(tp_mpc_options_init(&bad, TP_MPC_OPTIONS_VERSION) == TP_OK);
    bad.version = 9;
    CHECK_ERROR(tp_mpc_create(&mpc, &bad), TP_ERR_VERSION, "tp_mpc_create", "version 9", NULL);
    CHECK_ERROR(tp_mpc_create(&mpc, NULL), TP_ERR_NULL_POINTER, "tp_mpc_create", "opts", NULL);
    CHECK_ERROR(tp_mpc_create(NULL, &opts), TP_ERR_NULL_POINTER, "tp_mpc_create", "out", NULL);
    CHECK(mpc == NULL);
  }
  /* a short horizon takes a reference of its own length */
  {
    tp_mpc_options short_opts;
    double ref[8 * 3];
    mpc = NULL;
    CHECK(tp_mpc_options_init(&short_opts, TP_MPC_OPTIONS_VERSION) == TP_OK);
    short_opts.horizon_steps = 2;
    CHECK(tp_mpc_create(&mpc, &short_opts) == TP_OK && mpc != NULL);
    for (k = 0; k < 3; ++k) memcpy(ref + 8 * k, x0, sizeof x0);
    CHECK(tp_mpc_solve(mpc, x0, ref, NULL, &solution) == TP_OK);
    CHECK(near(solution.u0[0], short_opts.gravity, 1e-3));
    tp_mpc_free(mpc);
  }
}

/* ---- flying ---------------------------------------------------------------------------------- */

static int g_progress_calls = 0;
static int g_progress_monotone = 1;
static double g_progress_last = -1;
static void on_progress(double fraction, void* user) {
  ++g_progress_calls;
  if (!(fraction >= g_progress_last && fraction >= 0 && fraction <= 1)) g_progress_monotone = 0;
  g_progress_last = fraction;
  if (user != (void*)&g_progress_calls) g_progress_monotone = 0;
}

static void test_fly_options(const tp_scene* scene) {
  tp_fly_options opts;
  memset(&opts, 0xAB, sizeof opts);
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  CHECK(opts.version == TP_FLY_OPTIONS_VERSION && opts.v_max > 0 && opts.a_max > 0);
  CHECK(opts.tracking_margin == 0.02);
  CHECK(opts.physics_rate > 0 && opts.control_rate > 0 && opts.publish_period > 0 &&
        opts.log_rate > 0);
  CHECK(opts.position_noise == 0 && opts.wind[0] == 0 && opts.wind[1] == 0 && opts.wind[2] == 0 &&
        opts.wind_gust == 0 && opts.command_delay == 0);
  CHECK(opts.progress == NULL && opts.progress_user == NULL && opts.cancel == NULL);
  CHECK(tp_scene_fly_options(scene, &opts) == TP_OK && opts.v_max == 1.0 && opts.a_max == 2.0);
  CHECK(tp_fly_options_default_disturbance(&opts) == TP_OK);
  CHECK(opts.wind[0] == 0.3 && opts.wind[1] == 0 && opts.wind[2] == 0 && opts.wind_gust == 0.2 &&
        opts.position_noise == 0.005);
  CHECK_ERROR(tp_fly_options_init(&opts, 4), TP_ERR_VERSION, "tp_fly_options_init", "version 4",
              NULL);
  CHECK_ERROR(tp_fly_options_init(NULL, TP_FLY_OPTIONS_VERSION), TP_ERR_NULL_POINTER,
              "tp_fly_options_init", "opts", NULL);
  opts.version = 4;
  CHECK_ERROR(tp_scene_fly_options(scene, &opts), TP_ERR_VERSION, "tp_scene_fly_options",
              "version 4", NULL);
  CHECK_ERROR(tp_fly_options_default_disturbance(&opts), TP_ERR_VERSION,
              "tp_fly_options_default_disturbance", "version 4", NULL);
  CHECK_ERROR(tp_scene_fly_options(NULL, &opts), TP_ERR_NULL_POINTER, "tp_scene_fly_options",
              "scene", NULL);
  CHECK_ERROR(tp_fly_options_default_disturbance(NULL), TP_ERR_NULL_POINTER,
              "tp_fly_options_default_disturbance", "opts", NULL);
}

static void test_fly(const tp_scene* scene, const tp_path* path, const tp_path* unsolved) {
  tp_flight* flight = DUMMY(tp_flight);
  tp_flight_summary summary;
  tp_fly_options opts;
  size_t rows = 0, columns = 0, required = 0, i;
  double* log = NULL;

  /* defaults (opts NULL): the scene's limits, no disturbance */
  CHECK(tp_fly(scene, path, NULL, &flight) == TP_OK && flight != NULL);
  if (flight == NULL || flight == DUMMY(tp_flight)) return;
  memset(&summary, 0, sizeof summary);
  CHECK(tp_flight_summary_get(flight, &summary) == TP_OK);
  CHECK(summary.valid == 1);
  CHECK(summary.collisions == 0 && summary.taut_samples == 0 && summary.rule_violations == 0);
  CHECK(summary.flight_time > 0 && summary.simulated_time >= summary.flight_time);
  CHECK(summary.samples > 0 && summary.waypoints >= 2 && summary.refinements >= 0);
  CHECK(summary.position_error_max[0] < 0.1 && summary.position_error_max[1] < 0.1);
  CHECK(summary.position_error_rms[0] <= summary.position_error_max[0] &&
        summary.position_error_rms[1] <= summary.position_error_max[1]);
  CHECK(summary.position_error_max_overall >= summary.position_error_max[0] &&
        summary.position_error_max_overall >= summary.position_error_max[1]);
  CHECK(summary.mpc_solves > 0 && summary.mpc_failures == 0);
  CHECK(summary.min_clearance > 0);
  CHECK_ERROR(tp_flight_summary_get(NULL, &summary), TP_ERR_NULL_POINTER, "tp_flight_summary_get",
              "flight", NULL);
  CHECK_ERROR(tp_flight_summary_get(flight, NULL), TP_ERR_NULL_POINTER, "tp_flight_summary_get",
              "out", NULL);

  /* no problem: "" */
  {
    char text[8] = "xxxxxxx";
    CHECK_ERROR(tp_flight_problem(flight, NULL, 0, &required), TP_ERR_BUFFER_TOO_SMALL,
                "tp_flight_problem", "needed", NULL);
    CHECK(required == 1);
    CHECK(tp_flight_problem(flight, text, sizeof text, &required) == TP_OK && text[0] == '\0');
  }

  /* trajectories */
  {
    tp_trajectory* t = DUMMY(tp_trajectory);
    double duration = 0;
    CHECK(tp_flight_trajectory(flight, 1, &t) == TP_OK && t != NULL);
    CHECK(tp_trajectory_duration(t, &duration) == TP_OK &&
          near(duration, summary.flight_time, 1e-6));
    tp_trajectory_free(t);
    t = DUMMY(tp_trajectory);
    CHECK(tp_flight_trajectory(flight, 2, &t) == TP_OK && t != NULL);
    tp_trajectory_free(t);
    t = DUMMY(tp_trajectory);
    CHECK_ERROR(tp_flight_trajectory(flight, 3, &t), TP_ERR_INVALID_ARGUMENT,
                "tp_flight_trajectory", "uav", "got 3");
    CHECK(t == NULL);
    CHECK_ERROR(tp_flight_trajectory(flight, 1, NULL), TP_ERR_NULL_POINTER, "tp_flight_trajectory",
                "out", NULL);
  }

  /* the log: rows/columns protocol, header */
  {
    const char* header = tp_flight_log_header();
    CHECK(header != NULL && strncmp(header, "t,", 2) == 0);
    CHECK_ERROR(tp_flight_log(flight, NULL, 0, &rows, &columns), TP_ERR_BUFFER_TOO_SMALL,
                "tp_flight_log", "needed", NULL);
    CHECK(rows > 0 && columns > 0);
    CHECK(header != NULL && count_char(header, ',') + 1 == columns);
    CHECK(rows == (size_t)summary.samples);
    log = (double*)malloc(sizeof(double) * (rows + 1) * columns);
    CHECK(log != NULL);
    if (log != NULL) {
      size_t r2 = 0, c2 = 0;
      int monotone = 1, rules_ok = 1, finite = 1;
      for (i = 0; i < (rows + 1) * columns; ++i) log[i] = -7;
      CHECK_ERROR(tp_flight_log(flight, log, rows - 1, &r2, &c2), TP_ERR_BUFFER_TOO_SMALL,
                  "tp_flight_log", "needed", NULL);
      CHECK(r2 == rows && c2 == columns && log[0] == -7);
      CHECK(tp_flight_log(flight, log, rows + 1, &r2, &c2) == TP_OK && r2 == rows);
      CHECK(log[rows * columns] == -7);
      CHECK(tp_flight_log(flight, log, rows, NULL, NULL) == TP_OK);
      CHECK(log[0] == 0);
      for (i = 0; i < rows; ++i) {
        const double* row = log + i * columns;
        size_t c;
        if (i > 0 && !(row[0] > row[-(long)columns])) monotone = 0;
        /* columns 23 (rule) and 24 (taut) of the header */
        if (row[23] != TP_RULE_VALID || row[24] != 0) rules_ok = 0;
        for (c = 0; c < 20; ++c) finite &= isfinite(row[c]) != 0;
      }
      CHECK(monotone);
      CHECK(rules_ok);
      CHECK(finite);
      CHECK(near(log[(rows - 1) * columns], summary.simulated_time, 0.02));
      CHECK_ERROR(tp_flight_log(flight, NULL, rows, &r2, &c2), TP_ERR_NULL_POINTER, "tp_flight_log",
                  "out", NULL);
    }
    CHECK_ERROR(tp_flight_log(NULL, NULL, 0, &rows, &columns), TP_ERR_NULL_POINTER, "tp_flight_log",
                "flight", NULL);
  }

  /* CSV */
  {
    const char* sim = "/tmp/tetherplan_test_capi_plan_sim.csv";
    const char* trajectory = "/tmp/tetherplan_test_capi_plan_trajectory.csv";
    const char* bad = "/tmp/tetherplan_test_capi_plan_no_such_dir/sim.csv";
    char line[1024];
    remove(sim);
    remove(trajectory);
    CHECK(tp_flight_write_csv(flight, sim, trajectory) == TP_OK);
    /* sim.csv: the log's columns, then the rope log's */
    {
      char want[1024];
      snprintf(want, sizeof want, "%s,%s", tp_flight_log_header(), tp_flight_rope_log_header());
      CHECK(first_line(sim, line, sizeof line) && strcmp(line, want) == 0);
    }
    CHECK(first_line(trajectory, line, sizeof line) && strncmp(line, "t,", 2) == 0);
    {
      FILE* f = fopen(sim, "rb");
      size_t lines = 0;
      int c;
      if (f != NULL) {
        while ((c = fgetc(f)) != EOF) lines += (c == '\n');
        fclose(f);
      }
      CHECK(lines == rows + 1);
    }
    remove(sim);
    remove(trajectory);
    CHECK(tp_flight_write_csv(flight, NULL, NULL) == TP_OK);
    CHECK(tp_flight_write_csv(flight, sim, NULL) == TP_OK && file_exists(sim) &&
          !file_exists(trajectory));
    remove(sim);
    CHECK_ERROR(tp_flight_write_csv(flight, bad, NULL), TP_ERR_IO, "tp_flight_write_csv",
                "tetherplan_test_capi_plan_no_such_dir", NULL);
    CHECK(!file_exists(bad));
    CHECK_ERROR(tp_flight_write_csv(flight, NULL, bad), TP_ERR_IO, "tp_flight_write_csv",
                "tetherplan_test_capi_plan_no_such_dir", NULL);
    CHECK_ERROR(tp_flight_write_csv(NULL, sim, NULL), TP_ERR_NULL_POINTER, "tp_flight_write_csv",
                "flight", NULL);
    CHECK(!file_exists(sim));
  }
  free(log);
  tp_flight_free(flight);
  tp_flight_free(NULL);

  /* explicit options with a progress callback and the default disturbance */
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  CHECK(tp_scene_fly_options(scene, &opts) == TP_OK);
  CHECK(tp_fly_options_default_disturbance(&opts) == TP_OK);
  opts.progress = on_progress;
  opts.progress_user = &g_progress_calls;
  flight = NULL;
  CHECK(tp_fly(scene, path, &opts, &flight) == TP_OK && flight != NULL);
  CHECK(g_progress_calls > 0 && g_progress_monotone && g_progress_last == 1.0);
  if (flight != NULL) {
    CHECK(tp_flight_summary_get(flight, &summary) == TP_OK);
    CHECK(summary.valid == 1 && summary.collisions == 0 && summary.taut_samples == 0);
  }
  tp_flight_free(flight);

  /* errors */
  flight = DUMMY(tp_flight);
  CHECK_ERROR(tp_fly(scene, unsolved, NULL, &flight), TP_ERR_INVALID_ARGUMENT, "tp_fly", "solved",
              "invalid_goal");
  CHECK(flight == NULL);
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  opts.tracking_margin = -0.01;
  CHECK_ERROR(tp_fly(scene, path, &opts, &flight), TP_ERR_INVALID_ARGUMENT, "tp_fly",
              "tracking_margin", NULL);
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  opts.physics_rate = 0;
  CHECK_ERROR(tp_fly(scene, path, &opts, &flight), TP_ERR_INVALID_ARGUMENT, "tp_fly", NULL, NULL);
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  opts.v_max = 0;
  CHECK_ERROR(tp_fly(scene, path, &opts, &flight), TP_ERR_INVALID_ARGUMENT, "tp_fly", NULL, NULL);
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  opts.position_noise = -1;
  CHECK_ERROR(tp_fly(scene, path, &opts, &flight), TP_ERR_INVALID_ARGUMENT, "tp_fly", NULL, NULL);
  CHECK(tp_fly_options_init(&opts, TP_FLY_OPTIONS_VERSION) == TP_OK);
  opts.version = 0;
  CHECK_ERROR(tp_fly(scene, path, &opts, &flight), TP_ERR_VERSION, "tp_fly", "version 0", NULL);
  CHECK_ERROR(tp_fly(NULL, path, NULL, &flight), TP_ERR_NULL_POINTER, "tp_fly", "scene", NULL);
  CHECK_ERROR(tp_fly(scene, NULL, NULL, &flight), TP_ERR_NULL_POINTER, "tp_fly", "path", NULL);
  CHECK_ERROR(tp_fly(scene, path, NULL, NULL), TP_ERR_NULL_POINTER, "tp_fly", "out", NULL);
  CHECK(flight == NULL);
}

int main(int argc, char** argv) {
  tp_scene *scene = NULL, *planning = NULL;
  tp_path *path = NULL, *unsolved = NULL;

  find_scenarios(argc, argv);
  printf("scenarios: %s\n", g_scenarios);
  test_scene_load_errors();
  test_inside_obstacle();
  test_plan_null_options();
  test_plan_with_budget();
  test_trajectory();
  test_trajectory_pieces();
  test_pair_and_sync();
  test_mpc();

  CHECK(tp_scene_load(&scene, g_tunnel) == TP_OK && scene != NULL);
  if (scene == NULL) {
    fprintf(stderr, "cannot load %s: %s\n", g_tunnel, tp_last_error());
  } else {
    test_scene_queries(scene);
    test_with_margin(scene);
    test_plan_options(scene);
    test_plan_threads(scene);
    test_invalid_endpoints(scene, &unsolved);
    test_fly_options(scene);
    /* plan with the body grown by the flight's tracking margin; fly in the real scene */
    CHECK(tp_scene_with_margin(scene, 0.02, &planning) == TP_OK && planning != NULL);
    {
      /* the scenario's settings, on a budget rather than the clock */
      tp_plan_options opts;
      CHECK(tp_plan_options_init(&opts, TP_PLAN_OPTIONS_VERSION) == TP_OK);
      CHECK(tp_scene_plan_options(planning, &opts) == TP_OK);
      opts.time_limit = kNeverReachedS;
      opts.simplify_time = kNeverReachedS;
      CHECK(tp_plan_with_budget(planning, &opts, kCheckBudget, &path) == TP_OK && path != NULL);
    }
    /* the planning scene may be freed: paths made from it stay valid */
    tp_scene_free(planning);
    if (path != NULL) {
      int status = -1;
      CHECK(tp_path_outcome(path, &status, NULL) == TP_OK && status == TP_PLAN_SOLVED);
      if (status == TP_PLAN_SOLVED) {
        test_solved_path(scene, path);
        test_path_from_formation(scene, path);
        if (unsolved != NULL) test_fly(scene, path, unsolved);
      } else {
        fprintf(stderr, "tunnel not solved (status %d): flight tests skipped, counted failed\n",
                status);
      }
    }
  }
  tp_path_free(path);
  tp_path_free(unsolved);
  tp_path_free(NULL);
  tp_scene_free(scene);
  return check_report();
}
