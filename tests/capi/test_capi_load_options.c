/* Tests of tp_load_options from C99: the defaults, the version check, and each cap of
 * tp_scene_load_with_options refusing the tunnel scenario one unit below what it needs (with
 * TP_ERR_INVALID_ARGUMENT, a NULL handle and a message naming the cap and its value) and loading
 * it at exactly what it needs. The scenarios directory is argv[1], else $TETHERPLAN_SCENARIOS,
 * else derived from __FILE__. Prints "N passed, M failed" and returns non-zero on any failure. */

#include "tetherplan.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

static char g_dir[4000];
static char g_tunnel[4096];

/* A non-NULL pointer value to preset handle outputs with (never dereferenced). */
static int g_dummy_object;
#define DUMMY(type) ((type*)(void*)&g_dummy_object)

/* The size of a file in bytes (0 if unreadable). */
static uint64_t file_bytes(const char* path) {
  FILE* f = fopen(path, "rb");
  long size;
  if (f == NULL) return 0;
  size = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
  fclose(f);
  return size < 0 ? 0 : (uint64_t)size;
}

/* Loads the tunnel with `opts`: TP_OK and a scene (freed here), or `expected` with a NULL
 * handle and a message naming the cap `cap` and its value. */
static void check_load(const tp_load_options* opts, int expected, const char* cap,
                       unsigned long long value) {
  tp_scene* scene = DUMMY(tp_scene);
  char number[32];
  const int status = tp_scene_load_with_options(&scene, g_tunnel, opts);
  if (expected == TP_OK) {
    CHECK(status == TP_OK && scene != NULL);
    if (status != TP_OK) fprintf(stderr, "  %s = %llu: %s\n", cap, value, tp_last_error());
    tp_scene_free(status == TP_OK ? scene : NULL);
    return;
  }
  snprintf(number, sizeof number, "%llu", value);
  CHECK_ERROR(status, expected, "tp_scene_load_with_options", cap, number);
  CHECK(scene == NULL);
  CHECK(strstr(tp_last_error(), g_tunnel) != NULL); /* and the file */
}

static void test_defaults(void) {
  tp_load_options opts;
  memset(&opts, 0xA5, sizeof opts);
  CHECK(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION) == TP_OK);
  CHECK(opts.version == TP_LOAD_OPTIONS_VERSION);
  CHECK(opts.max_file_bytes == 1048576u); /* the values the header documents */
  CHECK(opts.max_obstacles == 1000u);
  CHECK(opts.max_scene_triangles == 5000000u);
  CHECK(opts.max_mesh_file_bytes == 536870912u);
  CHECK(opts.checker == TP_CHECKER_SCENARIO);

  CHECK_ERROR(tp_load_options_init(NULL, TP_LOAD_OPTIONS_VERSION), TP_ERR_NULL_POINTER,
              "tp_load_options_init", "opts", "NULL");
  {
    tp_load_options untouched;
    memset(&untouched, 0x5A, sizeof untouched);
    opts = untouched;
    CHECK_ERROR(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION + 1), TP_ERR_VERSION,
                "tp_load_options_init", "tp_load_options", "version 3");
    CHECK_ERROR(tp_load_options_init(&opts, 0), TP_ERR_VERSION, "tp_load_options_init", "version 0",
                NULL);
    CHECK(memcmp(&opts, &untouched, sizeof opts) == 0); /* nothing written on failure */
  }
}

static void test_load_arguments(void) {
  tp_load_options opts;
  tp_scene* scene = DUMMY(tp_scene);
  CHECK(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION) == TP_OK);
  CHECK_ERROR(tp_scene_load_with_options(NULL, g_tunnel, &opts), TP_ERR_NULL_POINTER,
              "tp_scene_load_with_options", "out", "NULL");
  CHECK_ERROR(tp_scene_load_with_options(&scene, NULL, &opts), TP_ERR_NULL_POINTER,
              "tp_scene_load_with_options", "path", "NULL");
  CHECK(scene == NULL);
  opts.version = TP_LOAD_OPTIONS_VERSION + 1;
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load_with_options(&scene, g_tunnel, &opts), TP_ERR_VERSION,
              "tp_scene_load_with_options", "tp_load_options", "version 3");
  CHECK(scene == NULL);
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load_with_options(&scene, "/nonexistent/tetherplan.yaml", NULL), TP_ERR_IO,
              "tp_scene_load_with_options", "/nonexistent/tetherplan.yaml", NULL);
  CHECK(scene == NULL);
  /* NULL options are the defaults: the same scene as tp_scene_load */
  check_load(NULL, TP_OK, "defaults", 0);
  /* a checker override: either narrowphase loads; another number is refused */
  CHECK(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION) == TP_OK);
  opts.checker = TP_CHECKER_FCL;
  scene = NULL;
  CHECK(tp_scene_load_with_options(&scene, g_tunnel, &opts) == TP_OK && scene != NULL);
  tp_scene_free(scene);
  opts.checker = 2;
  scene = DUMMY(tp_scene);
  CHECK_ERROR(tp_scene_load_with_options(&scene, g_tunnel, &opts), TP_ERR_INVALID_ARGUMENT,
              "tp_scene_load_with_options", "checker", "2");
  CHECK(scene == NULL);
  /* a version-1 struct has no checker field: the scenario's */
  opts.version = 1;
  scene = NULL;
  CHECK(tp_scene_load_with_options(&scene, g_tunnel, &opts) == TP_OK && scene != NULL);
  tp_scene_free(scene);
}

/* Each cap one below the tunnel's need refuses it; at its need the scene loads. */
static void test_each_cap(void) {
  char ground[4096], tunnel_mesh[4096];
  tp_scene* scene = NULL;
  tp_scene_info info;
  tp_load_options opts;
  size_t triangles = 0, i;
  uint64_t yaml_bytes, mesh_bytes;

  CHECK(tp_scene_load(&scene, g_tunnel) == TP_OK && scene != NULL);
  if (scene == NULL) return;
  CHECK(tp_scene_get_info(scene, &info) == TP_OK && info.obstacle_count == 2);
  for (i = 0; i < info.obstacle_count; ++i) {
    size_t v = 0, t = 0;
    CHECK(tp_scene_obstacle_mesh(scene, i, NULL, 0, &v, NULL, 0, &t) == TP_ERR_BUFFER_TOO_SMALL);
    triangles += t;
  }
  tp_scene_free(scene);
  snprintf(ground, sizeof ground, "%s/tunnel/ground.stl", g_dir);
  snprintf(tunnel_mesh, sizeof tunnel_mesh, "%s/tunnel/tunnel.stl", g_dir);
  yaml_bytes = file_bytes(g_tunnel);
  mesh_bytes =
      file_bytes(ground) > file_bytes(tunnel_mesh) ? file_bytes(ground) : file_bytes(tunnel_mesh);
  CHECK(yaml_bytes > 0 && mesh_bytes > 0 && triangles > 0);

  CHECK(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION) == TP_OK);
  opts.max_file_bytes = yaml_bytes - 1;
  check_load(&opts, TP_ERR_INVALID_ARGUMENT, "LoadLimits::max_file_bytes", yaml_bytes - 1);
  opts.max_file_bytes = yaml_bytes;
  check_load(&opts, TP_OK, "max_file_bytes", yaml_bytes);

  CHECK(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION) == TP_OK);
  opts.max_obstacles = info.obstacle_count - 1;
  check_load(&opts, TP_ERR_INVALID_ARGUMENT, "LoadLimits::max_obstacles", info.obstacle_count - 1);
  opts.max_obstacles = 0;
  check_load(&opts, TP_ERR_INVALID_ARGUMENT, "LoadLimits::max_obstacles", 0);
  opts.max_obstacles = info.obstacle_count;
  check_load(&opts, TP_OK, "max_obstacles", info.obstacle_count);

  CHECK(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION) == TP_OK);
  opts.max_scene_triangles = triangles - 1;
  check_load(&opts, TP_ERR_INVALID_ARGUMENT, "LoadLimits::max_scene_triangles", triangles - 1);
  opts.max_scene_triangles = triangles;
  check_load(&opts, TP_OK, "max_scene_triangles", triangles);

  CHECK(tp_load_options_init(&opts, TP_LOAD_OPTIONS_VERSION) == TP_OK);
  opts.max_mesh_file_bytes = mesh_bytes - 1;
  check_load(&opts, TP_ERR_INVALID_ARGUMENT, "LoadLimits::max_mesh_file_bytes", mesh_bytes - 1);
  opts.max_mesh_file_bytes = mesh_bytes;
  check_load(&opts, TP_OK, "max_mesh_file_bytes", mesh_bytes);

  /* every cap at the top of its type loads too */
  opts.max_file_bytes = UINT64_MAX;
  opts.max_obstacles = SIZE_MAX;
  opts.max_scene_triangles = SIZE_MAX;
  opts.max_mesh_file_bytes = UINT64_MAX;
  check_load(&opts, TP_OK, "every cap at its maximum", 0);
}

int main(int argc, char** argv) {
  find_scenario_dir(argc, argv, g_dir, sizeof g_dir);
  snprintf(g_tunnel, sizeof g_tunnel, "%s/tunnel/scenario.yaml", g_dir);
  printf("scenarios: %s\n", g_dir);
  test_defaults();
  test_load_arguments();
  test_each_cap();
  return check_report();
}
