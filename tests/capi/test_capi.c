/* Tests of the C ABI from C99: every function, every pointer argument NULL, NaN/inf, taut and
 * non-positive ropes, short buffers, wrong options versions and tp_last_error() after each
 * failure. Prints "N passed, M failed" and returns non-zero on any failure. */

#include "tetherplan.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

static int all_equal(const double* values, size_t n, double value) {
  size_t i;
  for (i = 0; i < n; ++i) {
    if (memcmp(&values[i], &value, sizeof value) != 0) return 0;
  }
  return 1;
}

static int all_equal_i32(const int32_t* values, size_t n, int32_t value) {
  size_t i;
  for (i = 0; i < n; ++i) {
    if (values[i] != value) return 0;
  }
  return 1;
}

static const double kSentinel = -12345.678;
static const double kPi = 3.14159265358979323846;

/* ---- version, errors, status strings --------------------------------------------------------- */

static void test_version_and_status(void) {
  const char* version = tp_version();
  char expected[64];
  int codes[] = {TP_OK,
                 TP_ERR_NULL_POINTER,
                 TP_ERR_INVALID_ARGUMENT,
                 TP_ERR_TAUT_ROPE,
                 TP_ERR_BUFFER_TOO_SMALL,
                 TP_ERR_VERSION,
                 TP_ERR_IO,
                 TP_ERR_PARSE,
                 TP_ERR_INTERNAL};
  size_t i, j;

  CHECK(strcmp(tp_last_error(), "") == 0); /* nothing failed yet on this thread */
  CHECK(version != NULL);
  snprintf(expected, sizeof expected, "%d.%d.%d", TP_VERSION_MAJOR, TP_VERSION_MINOR,
           TP_VERSION_PATCH);
  CHECK(version != NULL && strcmp(version, expected) == 0);
  CHECK(tp_version_number() == TP_VERSION_NUMBER);

  for (i = 0; i < sizeof codes / sizeof codes[0]; ++i) {
    const char* text = tp_status_string(codes[i]);
    CHECK(text != NULL && text[0] != '\0' && strcmp(text, "unknown status") != 0);
    for (j = 0; j < i; ++j) CHECK(strcmp(text, tp_status_string(codes[j])) != 0);
  }
  CHECK(strcmp(tp_status_string(TP_ERR_TAUT_ROPE), "taut rope") == 0);
  CHECK(strcmp(tp_status_string(12345), "unknown status") == 0);
  CHECK(strcmp(tp_status_string(-100), "unknown status") == 0);
}

/* ---- tp_catenary_solve ----------------------------------------------------------------------- */

static void fill_catenary(tp_catenary* c) {
  c->a = c->b = c->c = c->horizontal_span = c->sag = kSentinel;
  c->direction[0] = c->direction[1] = c->direction[2] = kSentinel;
  c->lowest_point[0] = c->lowest_point[1] = c->lowest_point[2] = kSentinel;
  c->vertical = 77;
}

static int catenary_untouched(const tp_catenary* c) {
  return all_equal(&c->a, 1, kSentinel) && all_equal(&c->sag, 1, kSentinel) &&
         all_equal(c->direction, 3, kSentinel) && all_equal(c->lowest_point, 3, kSentinel) &&
         c->vertical == 77;
}

static void test_catenary(void) {
  const double p1[3] = {1.0, 2.0, 3.0};
  const double p2[3] = {1.0 + 0.6 * 0.7, 2.0 + 0.8 * 0.7, 3.2};
  const double L = 1.0;
  tp_catenary c;
  double dh, arc, z2, bad[3];
  int i;

  fill_catenary(&c);
  CHECK(tp_catenary_solve(p1, p2, L, &c) == TP_OK);
  dh = 0.7;
  CHECK(near(c.horizontal_span, dh, 1e-12));
  CHECK(near(c.direction[0], 0.6, 1e-12) && near(c.direction[1], 0.8, 1e-12) &&
        c.direction[2] == 0.0);
  CHECK(c.vertical == 0 && c.a > 0);
  /* the curve passes through both mounts and is L long */
  CHECK(near(c.a * cosh((0 - c.b) / c.a) + c.c, p1[2], 1e-12));
  z2 = c.a * cosh((dh - c.b) / c.a) + c.c;
  CHECK(near(z2, p2[2], 1e-12));
  arc = c.a * (sinh((dh - c.b) / c.a) + sinh(c.b / c.a));
  CHECK(near(arc, L, 1e-12));
  /* the vertex lies within the span here, and is the lowest point */
  CHECK(c.b > 0 && c.b < dh);
  CHECK(near(c.lowest_point[2], c.a + c.c, 1e-12));
  CHECK(near(c.lowest_point[0], p1[0] + c.b * 0.6, 1e-12));
  CHECK(c.sag > 0 && c.sag < L);

  /* vertically aligned mounts */
  {
    const double q1[3] = {0, 0, 0}, q2[3] = {0, 0, 0.5};
    CHECK(tp_catenary_solve(q1, q2, 1.0, &c) == TP_OK);
    CHECK(c.vertical == 1 && c.a == 0);
    CHECK(near(c.lowest_point[2], -0.25, 1e-12));
  }
  /* steep: the lowest point is the lower mount */
  {
    const double q1[3] = {0, 0, 0}, q2[3] = {0.475, 0, 0.95 * 0.8660254037844386};
    CHECK(tp_catenary_solve(q1, q2, 1.0, &c) == TP_OK);
    CHECK(c.b < 0 || c.b > c.horizontal_span);
    CHECK(c.lowest_point[0] == 0 && c.lowest_point[1] == 0 && c.lowest_point[2] == 0);
  }

  /* NULL pointers */
  fill_catenary(&c);
  CHECK_ERROR(tp_catenary_solve(NULL, p2, L, &c), TP_ERR_NULL_POINTER, "tp_catenary_solve", "p1",
              "NULL");
  CHECK_ERROR(tp_catenary_solve(p1, NULL, L, &c), TP_ERR_NULL_POINTER, "tp_catenary_solve", "p2",
              "NULL");
  CHECK_ERROR(tp_catenary_solve(p1, p2, L, NULL), TP_ERR_NULL_POINTER, "tp_catenary_solve", "out",
              "NULL");
  /* NaN / inf in every coordinate and in the length */
  for (i = 0; i < 6; ++i) {
    char name[16];
    memcpy(bad, i < 3 ? p1 : p2, sizeof bad);
    bad[i % 3] = (i % 2) ? INFINITY : NAN;
    snprintf(name, sizeof name, "%s[%d]", i < 3 ? "p1" : "p2", i % 3);
    CHECK_ERROR(tp_catenary_solve(i < 3 ? bad : p1, i < 3 ? p2 : bad, L, &c),
                TP_ERR_INVALID_ARGUMENT, "tp_catenary_solve", name, "not finite");
  }
  CHECK_ERROR(tp_catenary_solve(p1, p2, NAN, &c), TP_ERR_INVALID_ARGUMENT, "tp_catenary_solve",
              "rope length", NULL);
  CHECK_ERROR(tp_catenary_solve(p1, p2, INFINITY, &c), TP_ERR_INVALID_ARGUMENT, "tp_catenary_solve",
              "rope length", NULL);
  /* negative and zero length */
  CHECK_ERROR(tp_catenary_solve(p1, p2, -1.0, &c), TP_ERR_INVALID_ARGUMENT, "tp_catenary_solve",
              "rope length", "> 0");
  CHECK_ERROR(tp_catenary_solve(p1, p2, 0.0, &c), TP_ERR_INVALID_ARGUMENT, "tp_catenary_solve",
              "rope length", "> 0");
  /* taut: exactly L apart, and further */
  {
    const double q2[3] = {1.75, 3.0, 3.0}; /* exactly 1.25 m from p1 */
    CHECK_ERROR(tp_catenary_solve(p1, q2, 1.25, &c), TP_ERR_TAUT_ROPE, "tp_catenary_solve", "taut",
                NULL);
    CHECK_ERROR(tp_catenary_solve(p1, q2, 0.5, &c), TP_ERR_TAUT_ROPE, "tp_catenary_solve", "taut",
                "length = 0.5");
  }
  CHECK(catenary_untouched(&c)); /* no failure wrote the output */
}

/* ---- tp_rope_points -------------------------------------------------------------------------- */

static void test_rope_points(void) {
  const double p1[3] = {0.0, 0.0, 1.0};
  const double p2[3] = {0.7, 0.0, 1.2};
  const double L = 1.0;
  enum { kN = 101, kSpare = 8 };
  double out[(kN + kSpare) * 3];
  double bad[3];
  size_t required = 0, i;
  double length = 0;

  for (i = 0; i < (kN + kSpare) * 3; ++i) out[i] = kSentinel;
  CHECK(tp_rope_points(p1, p2, L, kN, out, kN + kSpare, &required) == TP_OK);
  CHECK(required == kN);
  CHECK(memcmp(out, p1, sizeof p1) == 0);
  CHECK(memcmp(out + 3 * (kN - 1), p2, sizeof p2) == 0);
  CHECK(all_equal(out + 3 * kN, 3 * kSpare, kSentinel)); /* nothing beyond n points */
  for (i = 1; i < kN; ++i) {
    const double* a = out + 3 * (i - 1);
    const double* b = out + 3 * i;
    const double chord = sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                              (b[2] - a[2]) * (b[2] - a[2]));
    CHECK(chord <= L / (kN - 1) * (1 + 1e-12)); /* equally spaced in arc length */
    length += chord;
  }
  CHECK(near(length, L, 1e-3));
  CHECK(tp_rope_points(p1, p2, L, 2, out, 2, NULL) == TP_OK); /* required may be NULL */
  CHECK(memcmp(out, p1, sizeof p1) == 0 && memcmp(out + 3, p2, sizeof p2) == 0);

  /* size query: capacity 0 and no buffer */
  required = 0;
  CHECK_ERROR(tp_rope_points(p1, p2, L, kN, NULL, 0, &required), TP_ERR_BUFFER_TOO_SMALL,
              "tp_rope_points", "out_xyz", "needed");
  CHECK(required == kN);
  /* a short buffer: the size is reported and nothing is written */
  for (i = 0; i < (kN + kSpare) * 3; ++i) out[i] = kSentinel;
  required = 0;
  CHECK_ERROR(tp_rope_points(p1, p2, L, kN, out, kN - 1, &required), TP_ERR_BUFFER_TOO_SMALL,
              "tp_rope_points", "100 entries", "101 needed");
  CHECK(required == kN);
  CHECK(all_equal(out, (kN + kSpare) * 3, kSentinel));
  CHECK_ERROR(tp_rope_points(p1, p2, L, kN, out, kN - 1, NULL), TP_ERR_BUFFER_TOO_SMALL,
              "tp_rope_points", "out_xyz", NULL);

  /* NULL pointers */
  CHECK_ERROR(tp_rope_points(NULL, p2, L, kN, out, kN, &required), TP_ERR_NULL_POINTER,
              "tp_rope_points", "p1", "NULL");
  CHECK_ERROR(tp_rope_points(p1, NULL, L, kN, out, kN, &required), TP_ERR_NULL_POINTER,
              "tp_rope_points", "p2", "NULL");
  CHECK_ERROR(tp_rope_points(p1, p2, L, kN, NULL, kN, &required), TP_ERR_NULL_POINTER,
              "tp_rope_points", "out_xyz", "NULL");
  /* n < 2 */
  CHECK_ERROR(tp_rope_points(p1, p2, L, 1, out, kN, &required), TP_ERR_INVALID_ARGUMENT,
              "tp_rope_points", "n must be >= 2", "got 1");
  CHECK_ERROR(tp_rope_points(p1, p2, L, 0, out, kN, &required), TP_ERR_INVALID_ARGUMENT,
              "tp_rope_points", "n must be >= 2", "got 0");
  /* NaN / inf, negative length, taut */
  memcpy(bad, p2, sizeof bad);
  bad[2] = NAN;
  CHECK_ERROR(tp_rope_points(p1, bad, L, kN, out, kN, &required), TP_ERR_INVALID_ARGUMENT,
              "tp_rope_points", "p2[2]", "not finite");
  memcpy(bad, p1, sizeof bad);
  bad[0] = -INFINITY;
  CHECK_ERROR(tp_rope_points(bad, p2, L, kN, out, kN, &required), TP_ERR_INVALID_ARGUMENT,
              "tp_rope_points", "p1[0]", "not finite");
  CHECK_ERROR(tp_rope_points(p1, p2, NAN, kN, out, kN, &required), TP_ERR_INVALID_ARGUMENT,
              "tp_rope_points", "rope length", NULL);
  CHECK_ERROR(tp_rope_points(p1, p2, -2.0, kN, out, kN, &required), TP_ERR_INVALID_ARGUMENT,
              "tp_rope_points", "rope length", "> 0");
  CHECK_ERROR(tp_rope_points(p1, p2, 0.5, kN, out, kN, &required), TP_ERR_TAUT_ROPE,
              "tp_rope_points", "taut", NULL);
  for (i = 0; i < (kN + kSpare) * 3; ++i) out[i] = kSentinel;
  {
    const double q[3] = {0.75, 0.0, 2.0}; /* exactly 1.25 m from p1 */
    CHECK_ERROR(tp_rope_points(p1, q, 1.25, kN, out, kN, &required), TP_ERR_TAUT_ROPE,
                "tp_rope_points", "taut", "length = 1.25");
  }
  CHECK(all_equal(out, (kN + kSpare) * 3, kSentinel));
}

/* ---- formation ------------------------------------------------------------------------------- */

static void test_formation(void) {
  const double state[6] = {1.0, -2.0, 3.0, 0.7, 0.9, 0.3};
  double p1[3], p2[3], back[6], bad[6];
  double h[3];
  int i;

  CHECK(tp_formation_decompose(state, p1, p2) == TP_OK);
  h[0] = 0.45 * cos(0.3) * cos(0.7);
  h[1] = 0.45 * cos(0.3) * sin(0.7);
  h[2] = 0.45 * sin(0.3);
  for (i = 0; i < 3; ++i) {
    CHECK(near(p1[i], state[i] + h[i], 1e-15));
    CHECK(near(p2[i], state[i] - h[i], 1e-15));
  }
  CHECK(tp_formation_compose(p1, p2, back) == TP_OK);
  for (i = 0; i < 6; ++i) CHECK(near(back[i], state[i], 1e-14));
  {
    const double a[3] = {-1, 0, 0}, b[3] = {0, 0, 0};
    CHECK(tp_formation_compose(a, b, back) == TP_OK);
    CHECK(back[3] == kPi); /* yaw in (-pi, pi] */
    CHECK(back[4] == 1.0 && back[5] == 0.0);
  }

  /* NULL pointers: decompose */
  for (i = 0; i < 6; ++i) back[i] = kSentinel;
  p1[0] = p2[0] = kSentinel;
  CHECK_ERROR(tp_formation_decompose(NULL, p1, p2), TP_ERR_NULL_POINTER, "tp_formation_decompose",
              "state", "NULL");
  CHECK_ERROR(tp_formation_decompose(state, NULL, p2), TP_ERR_NULL_POINTER,
              "tp_formation_decompose", "out_p1", "NULL");
  CHECK_ERROR(tp_formation_decompose(state, p1, NULL), TP_ERR_NULL_POINTER,
              "tp_formation_decompose", "out_p2", "NULL");
  CHECK(p1[0] == kSentinel && p2[0] == kSentinel);
  /* NaN / inf: decompose */
  for (i = 0; i < 6; ++i) {
    char name[16];
    memcpy(bad, state, sizeof bad);
    bad[i] = (i % 2) ? -INFINITY : NAN;
    snprintf(name, sizeof name, "state[%d]", i);
    CHECK_ERROR(tp_formation_decompose(bad, p1, p2), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_decompose", name, "not finite");
  }
  CHECK(p1[0] == kSentinel && p2[0] == kSentinel);

  /* compose */
  CHECK(tp_formation_decompose(state, p1, p2) == TP_OK);
  CHECK_ERROR(tp_formation_compose(NULL, p2, back), TP_ERR_NULL_POINTER, "tp_formation_compose",
              "p1", "NULL");
  CHECK_ERROR(tp_formation_compose(p1, NULL, back), TP_ERR_NULL_POINTER, "tp_formation_compose",
              "p2", "NULL");
  CHECK_ERROR(tp_formation_compose(p1, p2, NULL), TP_ERR_NULL_POINTER, "tp_formation_compose",
              "out_state", "NULL");
  CHECK_ERROR(tp_formation_compose(p1, p1, back), TP_ERR_INVALID_ARGUMENT, "tp_formation_compose",
              "coincide", NULL);
  {
    double q[3];
    memcpy(q, p2, sizeof q);
    q[1] = INFINITY;
    CHECK_ERROR(tp_formation_compose(p1, q, back), TP_ERR_INVALID_ARGUMENT, "tp_formation_compose",
                "p2[1]", "not finite");
    CHECK_ERROR(tp_formation_compose(q, p2, back), TP_ERR_INVALID_ARGUMENT, "tp_formation_compose",
                "p1[1]", "not finite");
  }
  CHECK(all_equal(back, 6, kSentinel)); /* no failure wrote the output */
}

static void test_check_limits(void) {
  const tp_formation_limits limits = {0.3, 1.0, -0.5, 0.5};
  const double L = 1.2;
  double state[6] = {0, 0, 1, 0, 0.5, 0};
  int rule = -1;

  CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK && rule == TP_LIMIT_OK);
  state[4] = 0.2;
  CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK &&
        rule == TP_LIMIT_DISTANCE_BELOW_MIN);
  state[4] = 1.1;
  CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK &&
        rule == TP_LIMIT_DISTANCE_ABOVE_MAX);
  state[4] = 0.5;
  state[5] = -0.6;
  CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK &&
        rule == TP_LIMIT_THETA_BELOW_MIN);
  state[5] = 0.6;
  CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK &&
        rule == TP_LIMIT_THETA_ABOVE_MAX);
  /* a non-finite state is an outcome, not an error */
  state[5] = NAN;
  CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK &&
        rule == TP_LIMIT_NON_FINITE);
  state[5] = 0;
  state[0] = INFINITY;
  CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK &&
        rule == TP_LIMIT_NON_FINITE);
  state[0] = 0;

  rule = 99;
  CHECK_ERROR(tp_formation_check_limits(NULL, L, state, &rule), TP_ERR_NULL_POINTER,
              "tp_formation_check_limits", "limits", "NULL");
  CHECK_ERROR(tp_formation_check_limits(&limits, L, NULL, &rule), TP_ERR_NULL_POINTER,
              "tp_formation_check_limits", "state", "NULL");
  CHECK_ERROR(tp_formation_check_limits(&limits, L, state, NULL), TP_ERR_NULL_POINTER,
              "tp_formation_check_limits", "out_rule", "NULL");
  /* invalid limits */
  {
    tp_formation_limits bad = limits;
    bad.distance_min = 0;
    CHECK_ERROR(tp_formation_check_limits(&bad, L, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "limits->distance_min", "> 0");
    bad = limits;
    bad.distance_min = 1.1;
    CHECK_ERROR(tp_formation_check_limits(&bad, L, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "limits->distance_max", ">= the minimum");
    bad = limits;
    CHECK_ERROR(tp_formation_check_limits(&bad, 1.0, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "limits->distance_max", "rope_length");
    CHECK_ERROR(tp_formation_check_limits(&bad, -1.0, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "rope_length", "> 0");
    CHECK_ERROR(tp_formation_check_limits(&bad, NAN, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "finite", NULL);
    bad.theta_max = 2.0;
    CHECK_ERROR(tp_formation_check_limits(&bad, L, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "limits->theta_max", "pi/2");
    bad = limits;
    bad.theta_min = 0.6;
    CHECK_ERROR(tp_formation_check_limits(&bad, L, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "limits->theta_max", ">= the minimum");
    bad = limits;
    bad.distance_max = NAN;
    CHECK_ERROR(tp_formation_check_limits(&bad, L, state, &rule), TP_ERR_INVALID_ARGUMENT,
                "tp_formation_check_limits", "finite", NULL);
  }
  CHECK(rule == 99);
}

/* ---- body ------------------------------------------------------------------------------------ */

static void test_body_options(void) {
  tp_body_options opts;
  memset(&opts, 0xAB, sizeof opts);
  CHECK(tp_body_options_init(&opts, TP_BODY_OPTIONS_VERSION) == TP_OK);
  CHECK(opts.version == TP_BODY_OPTIONS_VERSION);
  CHECK(opts.uav_radius == 0.08 && opts.horizontal_offset == 0.05 && opts.thickness == 0.1 &&
        opts.vertical_margin == 0.03 && opts.directions == 24);

  memset(&opts, 0xAB, sizeof opts);
  CHECK_ERROR(tp_body_options_init(&opts, TP_BODY_OPTIONS_VERSION + 1), TP_ERR_VERSION,
              "tp_body_options_init", "version 2", NULL);
  CHECK_ERROR(tp_body_options_init(&opts, 0), TP_ERR_VERSION, "tp_body_options_init", "version 0",
              NULL);
  {
    tp_body_options untouched;
    memset(&untouched, 0xAB, sizeof untouched);
    CHECK(memcmp(&opts, &untouched, sizeof opts) == 0);
  }
  CHECK_ERROR(tp_body_options_init(NULL, TP_BODY_OPTIONS_VERSION), TP_ERR_NULL_POINTER,
              "tp_body_options_init", "opts", "NULL");
}

/* Each directed edge once, with its reverse: a closed, consistently oriented mesh. */
static int mesh_is_closed(const int32_t* triangles, size_t triangle_count, size_t vertex_count) {
  size_t t, u, e, f;
  for (t = 0; t < triangle_count; ++t) {
    for (e = 0; e < 3; ++e) {
      const int32_t a = triangles[3 * t + e], b = triangles[3 * t + (e + 1) % 3];
      int same = 0, reverse = 0;
      if (a < 0 || b < 0 || (size_t)a >= vertex_count || (size_t)b >= vertex_count) return 0;
      for (u = 0; u < triangle_count; ++u) {
        for (f = 0; f < 3; ++f) {
          const int32_t c = triangles[3 * u + f], d = triangles[3 * u + (f + 1) % 3];
          same += (c == a && d == b);
          reverse += (c == b && d == a);
        }
      }
      if (same != 1 || reverse != 1) return 0;
    }
  }
  return 1;
}

static double signed_volume(const double* v, const int32_t* triangles, size_t triangle_count) {
  double volume = 0;
  size_t t;
  for (t = 0; t < triangle_count; ++t) {
    const double* a = v + 3 * triangles[3 * t];
    const double* b = v + 3 * triangles[3 * t + 1];
    const double* c = v + 3 * triangles[3 * t + 2];
    volume += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
              a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return volume / 6;
}

static void test_body_mesh(void) {
  enum { kK = 24, kV = 2 * kK, kT = 4 * kK - 4, kSpare = 5 };
  const double state[6] = {0.5, -1.0, 2.0, 0.4, 0.7, 0.2};
  const double L = 1.0;
  double vertices[(kV + kSpare) * 3];
  int32_t triangles[(kT + kSpare) * 3];
  size_t vertex_count = 0, triangle_count = 0, i;
  tp_body_options opts;
  double bad[6];

  CHECK(tp_body_options_init(&opts, TP_BODY_OPTIONS_VERSION) == TP_OK);
  for (i = 0; i < (kV + kSpare) * 3; ++i) vertices[i] = kSentinel;
  for (i = 0; i < (kT + kSpare) * 3; ++i) triangles[i] = -7;

  /* size query with NULL buffers */
  CHECK_ERROR(tp_body_mesh(state, L, &opts, NULL, 0, &vertex_count, NULL, 0, &triangle_count),
              TP_ERR_BUFFER_TOO_SMALL, "tp_body_mesh", "needed", NULL);
  CHECK(vertex_count == kV && triangle_count == kT);
  /* exact capacities: nothing written beyond */
  vertex_count = triangle_count = 0;
  CHECK(tp_body_mesh(state, L, &opts, vertices, kV, &vertex_count, triangles, kT,
                     &triangle_count) == TP_OK);
  CHECK(vertex_count == kV && triangle_count == kT);
  CHECK(all_equal(vertices + 3 * kV, 3 * kSpare, kSentinel));
  CHECK(all_equal_i32(triangles + 3 * kT, 3 * kSpare, -7));
  CHECK(mesh_is_closed(triangles, kT, kV));
  CHECK(signed_volume(vertices, triangles, kT) > 0);
  for (i = 0; i < 3 * kV; ++i) CHECK(isfinite(vertices[i]));
  /* opts NULL = the defaults; counts may be NULL; larger capacities are fine */
  {
    double v2[(kV + kSpare) * 3];
    int32_t t2[(kT + kSpare) * 3];
    CHECK(tp_body_mesh(state, L, NULL, v2, kV + kSpare, NULL, t2, kT + kSpare, NULL) == TP_OK);
    CHECK(memcmp(v2, vertices, sizeof(double) * 3 * kV) == 0);
    CHECK(memcmp(t2, triangles, sizeof(int32_t) * 3 * kT) == 0);
  }
  /* other K */
  {
    double v8[16 * 3];
    int32_t t8[28 * 3];
    opts.directions = 8;
    CHECK(tp_body_mesh(state, L, &opts, v8, 16, &vertex_count, t8, 28, &triangle_count) == TP_OK);
    CHECK(vertex_count == 16 && triangle_count == 28 && mesh_is_closed(t8, 28, 16));
    CHECK(signed_volume(v8, t8, 28) > signed_volume(vertices, triangles, kT));
    opts.directions = 24;
  }

  /* short buffers: the sizes are reported and nothing is written */
  for (i = 0; i < (kV + kSpare) * 3; ++i) vertices[i] = kSentinel;
  for (i = 0; i < (kT + kSpare) * 3; ++i) triangles[i] = -7;
  vertex_count = triangle_count = 0;
  CHECK_ERROR(tp_body_mesh(state, L, &opts, vertices, kV - 1, &vertex_count, triangles, kT,
                           &triangle_count),
              TP_ERR_BUFFER_TOO_SMALL, "tp_body_mesh", "vertices_xyz", "48 needed");
  CHECK(vertex_count == kV && triangle_count == kT);
  vertex_count = triangle_count = 0;
  CHECK_ERROR(tp_body_mesh(state, L, &opts, vertices, kV, &vertex_count, triangles, kT - 1,
                           &triangle_count),
              TP_ERR_BUFFER_TOO_SMALL, "tp_body_mesh", "triangles", "92 needed");
  CHECK(vertex_count == kV && triangle_count == kT);
  CHECK_ERROR(tp_body_mesh(state, L, &opts, vertices, 0, NULL, triangles, 0, NULL),
              TP_ERR_BUFFER_TOO_SMALL, "tp_body_mesh", "needed", NULL);
  CHECK(all_equal(vertices, (kV + kSpare) * 3, kSentinel));
  CHECK(all_equal_i32(triangles, (kT + kSpare) * 3, -7));

  /* NULL pointers */
  CHECK_ERROR(tp_body_mesh(NULL, L, &opts, vertices, kV, NULL, triangles, kT, NULL),
              TP_ERR_NULL_POINTER, "tp_body_mesh", "state", "NULL");
  CHECK_ERROR(tp_body_mesh(state, L, &opts, NULL, kV, NULL, triangles, kT, NULL),
              TP_ERR_NULL_POINTER, "tp_body_mesh", "vertices_xyz", "NULL");
  CHECK_ERROR(tp_body_mesh(state, L, &opts, vertices, kV, NULL, NULL, kT, NULL),
              TP_ERR_NULL_POINTER, "tp_body_mesh", "triangles", "NULL");
  /* NaN / inf */
  for (i = 0; i < 6; ++i) {
    char name[16];
    memcpy(bad, state, sizeof bad);
    bad[i] = (i % 2) ? INFINITY : NAN;
    snprintf(name, sizeof name, "state[%d]", (int)i);
    CHECK_ERROR(tp_body_mesh(bad, L, &opts, vertices, kV, NULL, triangles, kT, NULL),
                TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", name, "not finite");
  }
  CHECK_ERROR(tp_body_mesh(state, NAN, &opts, vertices, kV, NULL, triangles, kT, NULL),
              TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "rope_length", NULL);
  /* negative / zero rope length, taut rope */
  CHECK_ERROR(tp_body_mesh(state, -1.0, &opts, vertices, kV, NULL, triangles, kT, NULL),
              TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "rope_length", "> 0");
  CHECK_ERROR(tp_body_mesh(state, 0.0, &opts, vertices, kV, NULL, triangles, kT, NULL),
              TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "rope_length", "> 0");
  CHECK_ERROR(tp_body_mesh(state, 0.7, &opts, vertices, kV, NULL, triangles, kT, NULL),
              TP_ERR_TAUT_ROPE, "tp_body_mesh", "taut", "d = 0.7");
  CHECK_ERROR(tp_body_mesh(state, 0.5, &opts, vertices, kV, NULL, triangles, kT, NULL),
              TP_ERR_TAUT_ROPE, "tp_body_mesh", "taut", NULL);
  /* options: wrong version, invalid margins */
  {
    tp_body_options o = opts;
    o.version = TP_BODY_OPTIONS_VERSION + 1;
    CHECK_ERROR(tp_body_mesh(state, L, &o, vertices, kV, NULL, triangles, kT, NULL), TP_ERR_VERSION,
                "tp_body_mesh", "version 2", NULL);
    o.version = 0;
    CHECK_ERROR(tp_body_mesh(state, L, &o, NULL, 0, NULL, NULL, 0, NULL), TP_ERR_VERSION,
                "tp_body_mesh", "version", NULL);
    o = opts;
    o.uav_radius = 0;
    CHECK_ERROR(tp_body_mesh(state, L, &o, vertices, kV, NULL, triangles, kT, NULL),
                TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "uav_radius", NULL);
    o = opts;
    o.thickness = NAN;
    CHECK_ERROR(tp_body_mesh(state, L, &o, vertices, kV, NULL, triangles, kT, NULL),
                TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "thickness", NULL);
    o = opts;
    o.horizontal_offset = -0.1;
    CHECK_ERROR(tp_body_mesh(state, L, &o, vertices, kV, NULL, triangles, kT, NULL),
                TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "horizontal_offset", NULL);
    o = opts;
    o.vertical_margin = INFINITY;
    CHECK_ERROR(tp_body_mesh(state, L, &o, vertices, kV, NULL, triangles, kT, NULL),
                TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "vertical_margin", NULL);
    o = opts;
    o.directions = 7;
    CHECK_ERROR(tp_body_mesh(state, L, &o, vertices, kV, NULL, triangles, kT, NULL),
                TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "directions", NULL);
    o.directions = 257;
    CHECK_ERROR(tp_body_mesh(state, L, &o, vertices, kV, NULL, triangles, kT, NULL),
                TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "directions", NULL);
  }
  CHECK(all_equal(vertices, (kV + kSpare) * 3, kSentinel));
  CHECK(all_equal_i32(triangles, (kT + kSpare) * 3, -7));
}

/* Degenerate geometry: coincident mounts hang straight down; a body needs d > 0. */
static void test_degenerate_geometry(void) {
  const double p[3] = {0.5, -0.5, 2.0};
  const double L = 1.0;
  double out[5 * 3];
  double vertices[48 * 3];
  int32_t triangles[92 * 3];
  size_t required = 0, i, j;
  tp_catenary c;

  fill_catenary(&c);
  CHECK(tp_catenary_solve(p, p, L, &c) == TP_OK);
  CHECK(c.vertical == 1 && c.a == 0 && c.horizontal_span == 0);
  CHECK(near(c.lowest_point[0], p[0], 1e-15) && near(c.lowest_point[1], p[1], 1e-15) &&
        near(c.lowest_point[2], p[2] - L / 2, 1e-12));
  CHECK(near(c.sag, L / 2, 1e-12));
  CHECK(tp_rope_points(p, p, L, 5, out, 5, &required) == TP_OK && required == 5);
  CHECK(memcmp(out, p, sizeof p) == 0 && memcmp(out + 12, p, sizeof p) == 0);
  CHECK(near(out[3 * 2 + 2], p[2] - L / 2, 1e-12)); /* the middle point is the lowest */
  for (i = 0; i < 5; ++i) CHECK(near(out[3 * i], p[0], 1e-12) && near(out[3 * i + 1], p[1], 1e-12));

  /* d <= 0: the UAVs coincide or are swapped, no body (an invalid argument, not taut) */
  {
    double states[2][6] = {{0, 0, 1, 0, 0.0, 0}, {0, 0, 1, 0, -0.5, 0}};
    for (i = 0; i < 2; ++i) {
      for (j = 0; j < 3 * 48; ++j) vertices[j] = kSentinel;
      CHECK_ERROR(tp_body_mesh(states[i], L, NULL, vertices, 48, NULL, triangles, 92, NULL),
                  TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", NULL, NULL);
      CHECK(all_equal(vertices, 3 * 48, kSentinel));
    }
  }
  /* a non-positive d breaks the distance limit; it is not an error */
  {
    const tp_formation_limits limits = {0.3, 0.9, -1.0, 1.0};
    const double state[6] = {0, 0, 1, 0, -0.5, 0};
    int rule = -1;
    CHECK(tp_formation_check_limits(&limits, L, state, &rule) == TP_OK &&
          rule == TP_LIMIT_DISTANCE_BELOW_MIN);
  }
}

/* tp_last_error() keeps the last failure's message across successful calls. */
static void test_last_error_persists(void) {
  const double p[3] = {0, 0, 0};
  double state[6];
  CHECK_ERROR(tp_formation_compose(p, p, state), TP_ERR_INVALID_ARGUMENT, "tp_formation_compose",
              "coincide", NULL);
  CHECK(tp_version_number() == TP_VERSION_NUMBER);
  CHECK(strstr(tp_last_error(), "coincide") != NULL);
}

int main(void) {
  test_version_and_status();
  test_catenary();
  test_rope_points();
  test_formation();
  test_check_limits();
  test_body_options();
  test_body_mesh();
  test_degenerate_geometry();
  test_last_error_persists();
  return check_report();
}
