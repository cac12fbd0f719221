/* Plans a bundled scenario (default: the tunnel) with the settings of its scenario file and
 * prints the waypoints of both UAVs. Uses only tetherplan.h and libtetherplan: see
 * examples/README.md for building it against an installed tetherplan (CMake or pkg-config).
 *   plan_tunnel SCENARIO.yaml
 * Exit status: 0 solved, 2 not solved, 1 error. */

#include <stdio.h>
#include <stdlib.h>

#include "tetherplan.h"

static int fail(const char* what) {
  fprintf(stderr, "plan_tunnel: %s: %s\n", what, tp_last_error());
  return 1;
}

/* The waypoints of one UAV into a new array of *count x 3 doubles (m); NULL on error. A first
 * call with no buffer asks for the size (TP_ERR_BUFFER_TOO_SMALL, *count set). */
static double* uav_waypoints(const tp_path* path, int uav, size_t* count) {
  double* points;
  int status = tp_path_uav(path, uav, NULL, 0, count);
  if (status != TP_OK && status != TP_ERR_BUFFER_TOO_SMALL) return NULL;
  points = malloc((*count > 0 ? *count : 1) * 3 * sizeof(double));
  if (points != NULL && tp_path_uav(path, uav, points, *count, count) != TP_OK) {
    free(points);
    return NULL;
  }
  return points;
}

int main(int argc, char** argv) {
  tp_scene* scene = NULL;
  tp_path* path = NULL;
  tp_plan_stats stats;
  double *uav1 = NULL, *uav2 = NULL;
  size_t n1 = 0, n2 = 0, k;
  int status = 0, rule = 0, exit_code = 1;
  if (argc != 2) {
    fprintf(stderr, "usage: plan_tunnel SCENARIO.yaml\n");
    return 1;
  }
  printf("tetherplan %s\n", tp_version());
  if (tp_scene_load(&scene, argv[1]) != TP_OK) return fail("load");
  if (tp_plan(scene, NULL, &path) != TP_OK) {
    exit_code = fail("plan");
  } else if (tp_path_outcome(path, &status, &rule) != TP_OK ||
             tp_path_stats(path, &stats) != TP_OK) {
    exit_code = fail("path");
  } else if (status != TP_PLAN_SOLVED) {
    printf("not solved: %s\n", tp_plan_status_string(status));
    exit_code = 2;
  } else if ((uav1 = uav_waypoints(path, 1, &n1)) == NULL ||
             (uav2 = uav_waypoints(path, 2, &n2)) == NULL || n1 != n2) {
    exit_code = fail("waypoints");
  } else {
    printf("solved: %zu waypoints, UAV path lengths %.2f / %.2f m\n", n1, stats.uav1_length,
           stats.uav2_length);
    for (k = 0; k < n1; ++k) {
      printf("%3zu  uav1 [%7.3f %7.3f %7.3f]  uav2 [%7.3f %7.3f %7.3f]\n", k, uav1[3 * k],
             uav1[3 * k + 1], uav1[3 * k + 2], uav2[3 * k], uav2[3 * k + 1], uav2[3 * k + 2]);
    }
    exit_code = 0;
  }
  free(uav1);
  free(uav2);
  tp_path_free(path);
  tp_scene_free(scene);
  return exit_code;
}
