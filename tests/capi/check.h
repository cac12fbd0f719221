/* The check harness shared by the C99 tests of the C ABI: counts passes and failures, and
 * checks that a failing call returns the expected status with a tp_last_error() message that
 * names the function and the problem. Each test program includes it once. */
#ifndef TETHERPLAN_TESTS_CAPI_CHECK_H
#define TETHERPLAN_TESTS_CAPI_CHECK_H

#include "tetherplan.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int g_passed = 0;
static int g_failed = 0;

static void check_at(int ok, const char* what, const char* file, int line) {
  if (ok) {
    ++g_passed;
  } else {
    ++g_failed;
    fprintf(stderr, "%s:%d: FAILED: %s\n", file, line, what);
  }
}
#define CHECK(cond) check_at((cond) ? 1 : 0, #cond, __FILE__, __LINE__)

/* A failing call: `status` must be `expected`, and tp_last_error() must be non-empty and contain
 * the function's name and every one of up to two words naming the problem. */
static void check_error_at(int status, int expected, const char* function, const char* word1,
                           const char* word2, const char* call, const char* file, int line) {
  const char* message = tp_last_error();
  int ok = status == expected && message != NULL && message[0] != '\0' &&
           strstr(message, function) != NULL && (word1 == NULL || strstr(message, word1)) &&
           (word2 == NULL || strstr(message, word2));
  if (ok) {
    ++g_passed;
  } else {
    ++g_failed;
    fprintf(stderr,
            "%s:%d: FAILED: %s\n  status %d (want %d), tp_last_error() = \"%s\"\n"
            "  want it to name \"%s\"%s%s%s%s\n",
            file, line, call, status, expected, message ? message : "(NULL)", function,
            word1 ? ", \"" : "", word1 ? word1 : "", word2 ? "\", \"" : "", word2 ? word2 : "");
  }
}
#define CHECK_ERROR(call, expected, function, word1, word2) \
  check_error_at((call), (expected), (function), (word1), (word2), #call, __FILE__, __LINE__)

static inline int near(double a, double b, double tolerance) { return fabs(a - b) <= tolerance; }

/* Prints the closing "N passed, M failed" line and returns the exit status. */
static int check_report(void) {
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}

/* The bundled scenarios' folder into out[capacity]: argv[1], else $TETHERPLAN_SCENARIOS, else
 * <repo>/scenarios found from this file's path (__FILE__ of check.h), else ../scenarios. */
static inline void find_scenario_dir(int argc, char** argv, char* out, size_t capacity) {
  const char* env = getenv("TETHERPLAN_SCENARIOS");
  const char* marker = "tests/capi/";
  const char* file = __FILE__;
  const char* at = NULL;
  const char* p;
  if (argc > 1 && argv[1][0] != '\0') {
    snprintf(out, capacity, "%s", argv[1]);
  } else if (env != NULL && env[0] != '\0') {
    snprintf(out, capacity, "%s", env);
  } else {
    for (p = strstr(file, marker); p != NULL; p = strstr(p + 1, marker)) at = p;
    if (at != NULL) {
      snprintf(out, capacity, "%.*sscenarios", (int)(at - file), file);
    } else {
      snprintf(out, capacity, "../scenarios");
    }
  }
}

#endif /* TETHERPLAN_TESTS_CAPI_CHECK_H */
