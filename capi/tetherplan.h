/* tetherplan — the C ABI.
 *
 * Conventions (as libgit2 / zstd):
 *  - every function returns an int status: TP_OK (0) or a negative tp_status; the message of
 *    the last failure on the calling thread is tp_last_error();
 *  - outputs are written only on success, except that a failing tp_*_create / load sets its
 *    handle output to NULL and a short buffer still gets its required size reported; buffers
 *    are caller-owned, with a capacity argument and a required-size answer
 *    (TP_ERR_BUFFER_TOO_SMALL when the capacity is short);
 *  - option structs start with a `version` field and are initialised by tp_*_options_init; a
 *    newer version only appends fields, and structs of older versions stay accepted;
 *  - units are metres, seconds and radians; arrays of points are row-major [n][3] doubles;
 *  - a formation state is double[6] = {x, y, z, yaw, d, theta}.
 * Thread safety: every function is reentrant; handles may be shared for reading.
 * Handles: tp_x_free(NULL) is a no-op and tp_x_free frees only its handle: every handle owns
 * what it needs, so objects made from it (paths and grown scenes from a scene, trajectories
 * from a flight, a sync from its trajectories) stay valid after it is freed.
 */
#ifndef TETHERPLAN_H
#define TETHERPLAN_H

#include <stddef.h>
#include <stdint.h>

#if defined(TP_BUILDING_LIBRARY)
#define TP_API __attribute__((visibility("default")))
#else
#define TP_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define TP_VERSION_MAJOR 0
#define TP_VERSION_MINOR 1
#define TP_VERSION_PATCH 0
#define TP_VERSION_NUMBER (TP_VERSION_MAJOR * 10000 + TP_VERSION_MINOR * 100 + TP_VERSION_PATCH)

/** Status codes. Outcomes such as "planner timed out" are not errors and are reported apart. */
typedef enum tp_status {
  TP_OK = 0,
  TP_ERR_NULL_POINTER = -1,     /**< a required pointer argument is NULL */
  TP_ERR_INVALID_ARGUMENT = -2, /**< a value is NaN, infinite or out of its range */
  TP_ERR_TAUT_ROPE = -3,        /**< the UAVs are at least a rope length apart */
  TP_ERR_BUFFER_TOO_SMALL = -4, /**< the caller's buffer is short; the required size is set */
  TP_ERR_VERSION = -5,          /**< an options struct of an unknown version */
  TP_ERR_IO = -6,               /**< a file could not be read or written */
  TP_ERR_PARSE = -7,            /**< a file's content is malformed */
  TP_ERR_CANCELLED = -8,        /**< the call's tp_cancel token was requested; no outputs */
  TP_ERR_INTERNAL = -99         /**< an unexpected failure inside the library (a bug) */
} tp_status;

/** The runtime version, "MAJOR.MINOR.PATCH". */
TP_API const char* tp_version(void);
/** The runtime version as TP_VERSION_NUMBER. */
TP_API int tp_version_number(void);
/** The message of the last failed call on this thread ("" if none). Valid until the next
 *  failing call on the same thread. */
TP_API const char* tp_last_error(void);
/** A fixed description of a status code. */
TP_API const char* tp_status_string(int status);

/* ---- cancellation --------------------------------------------------------------------------- */

/** A caller-owned cancellation token: a lock-free atomic flag that tp_plan, tp_plan_with_budget,
 *  tp_fly and tp_fly_plan poll when given it through their options (the `cancel` field of
 *  version-2 option structs). Once it is requested they stop within about 100 ms (planning at
 *  its next termination check or simplification step, flight planning before its next repair
 *  round, simulation at its next control step) and return TP_ERR_CANCELLED with their handle
 *  outputs NULL. A request made after the last check lets the call finish normally. One token
 *  may serve several calls and threads; it stays requested until tp_cancel_reset. */
typedef struct tp_cancel tp_cancel;

/** A new token, not requested, into *out (NULL on failure). */
TP_API int tp_cancel_create(tp_cancel** out);
/** Requests cancellation. Thread-safe, and async-signal-safe for a non-NULL token (it only
 *  stores to a lock-free atomic): call it from a SIGINT handler or another thread while the
 *  token is in use. NULL gives TP_ERR_NULL_POINTER (setting the message, which is not
 *  async-signal-safe). */
TP_API int tp_cancel_request(tp_cancel* cancel);
/** Clears a request, so the token can serve a new call. Thread-safe; do not reset a token
 *  while a call it should stop is still running. */
TP_API int tp_cancel_reset(tp_cancel* cancel);
/** Frees a token (NULL is a no-op); no call may still be using it. */
TP_API void tp_cancel_free(tp_cancel* cancel);

/* ---- rope ---------------------------------------------------------------------------------- */

/** Catenary of a rope of length L between p1 and p2: in the vertical plane through the mounts,
 *  with u the horizontal coordinate from p1 (0) to p2 (horizontal_span), the rope height is
 *  a·cosh((u − b)/a) + c. For vertically aligned mounts `vertical` is 1 and a = 0. */
typedef struct tp_catenary {
  double a, b, c;
  double horizontal_span; /**< dh, m */
  double direction[3];    /**< unit horizontal direction from p1 to p2 */
  double lowest_point[3]; /**< the vertex if inside the span, else the lower mount */
  double sag;             /**< largest vertical chord-to-rope distance, m */
  int vertical;
} tp_catenary;

TP_API int tp_catenary_solve(const double p1[3], const double p2[3], double length,
                             tp_catenary* out);

/** n rope points (2 ≤ n ≤ 10,000,000), equally spaced in arc length from p1 to p2, into
 * out_xyz[capacity][3]. *required (may be NULL) receives n. */
TP_API int tp_rope_points(const double p1[3], const double p2[3], double length, size_t n,
                          double* out_xyz, size_t capacity, size_t* required);

/* ---- formation ----------------------------------------------------------------------------- */

/** state = compose(p1, p2): centre, yaw = atan2(y1−y2, x1−x2), d = |p1−p2|,
 *  theta = asin((z1−z2)/d). Fails with TP_ERR_INVALID_ARGUMENT if p1 == p2. */
TP_API int tp_formation_compose(const double p1[3], const double p2[3], double out_state[6]);
/** p1 = c + h, p2 = c − h, h = (d/2)(cos θ cos ψ, cos θ sin ψ, sin θ). Fails with
 *  TP_ERR_INVALID_ARGUMENT unless the state is finite, d = state[4] > 0 and
 *  θ = state[5] ∈ [−π/2, π/2]. */
TP_API int tp_formation_decompose(const double state[6], double out_p1[3], double out_p2[3]);

/** Which formation rule a state breaks. */
typedef enum tp_limit_rule {
  TP_LIMIT_OK = 0,
  TP_LIMIT_NON_FINITE = 1,
  TP_LIMIT_DISTANCE_BELOW_MIN = 2,
  TP_LIMIT_DISTANCE_ABOVE_MAX = 3,
  TP_LIMIT_THETA_BELOW_MIN = 4,
  TP_LIMIT_THETA_ABOVE_MAX = 5
} tp_limit_rule;

typedef struct tp_formation_limits {
  double distance_min, distance_max; /**< m, 0 < min <= max < rope length */
  double theta_min, theta_max;       /**< rad, within (−π/2, π/2) */
} tp_formation_limits;

/** Checks limits (validated against rope_length) and writes the rule `state` breaks, or
 *  TP_LIMIT_OK, into *out_rule. Breaking a rule is an outcome, not an error. */
TP_API int tp_formation_check_limits(const tp_formation_limits* limits, double rope_length,
                                     const double state[6], int* out_rule);

/* ---- V body -------------------------------------------------------------------------------- */

#define TP_BODY_OPTIONS_VERSION 1

typedef struct tp_body_options {
  unsigned int version;     /**< TP_BODY_OPTIONS_VERSION */
  double uav_radius;        /**< m, > 0; default 0.08 */
  double horizontal_offset; /**< m, >= 0; default 0.05 */
  double thickness;         /**< m, > 0; default 0.1 (effective max(thickness, 2·uav_radius)) */
  double vertical_margin;   /**< m, >= 0; default 0.03 */
  int directions;           /**< support directions K of the profile, 8..256; default 24 */
} tp_body_options;

/** Fills *opts with the defaults of `version`. */
TP_API int tp_body_options_init(tp_body_options* opts, unsigned int version);

/** The closed, outward-oriented, convex body mesh of `state` for a rope of length L:
 *  2K vertices into vertices_xyz[vertex_capacity][3] and 4K − 4 triangles (vertex indices)
 *  into triangles[triangle_capacity][3]. opts may be NULL for the defaults.
 *  *vertex_count / *triangle_count (may be NULL) receive the sizes needed. */
TP_API int tp_body_mesh(const double state[6], double rope_length, const tp_body_options* opts,
                        double* vertices_xyz, size_t vertex_capacity, size_t* vertex_count,
                        int32_t* triangles, size_t triangle_capacity, size_t* triangle_count);

/* ---- scenes and state validity -------------------------------------------------------------- */

/** A loaded scenario: obstacles, rope, margins, limits, start and goal. Immutable; may be shared
 *  between threads. */
typedef struct tp_scene tp_scene;

/** Loads a scenario YAML file and its meshes. Errors: TP_ERR_IO (missing file), TP_ERR_PARSE
 *  (malformed YAML), TP_ERR_INVALID_ARGUMENT (a bad key or value; the message names the file,
 *  the key and the value). */
TP_API int tp_scene_load(tp_scene** out, const char* path);

/** Version 2 appends `checker`; version-1 structs (without it) are still accepted. */
#define TP_LOAD_OPTIONS_VERSION 2

/** The narrowphase of the validity check (the scenario key `checker`): TP_CHECKER_SAT, the
 *  separating-axis test made for the V body, or TP_CHECKER_FCL, FCL's GJK/MPR through libccd,
 *  the reference. TP_CHECKER_SCENARIO keeps the scenario file's choice. */
typedef enum tp_checker {
  TP_CHECKER_SCENARIO = -1,
  TP_CHECKER_SAT = 0,
  TP_CHECKER_FCL = 1
} tp_checker;

/** Resource caps of tp_scene_load_with_options, so that a hostile file is refused quickly
 *  instead of exhausting memory or time; tp_scene_load uses the defaults. A scenario beyond a cap
 *  fails with TP_ERR_INVALID_ARGUMENT, the message naming the file, the cap
 *  ("LoadLimits::max_obstacles": the field of the same name) and the value found. Every value of
 *  a field's type is accepted (0 refuses every obstacle, triangle or non-empty file). */
typedef struct tp_load_options {
  unsigned int version;         /**< TP_LOAD_OPTIONS_VERSION (or 1) */
  uint64_t max_file_bytes;      /**< bytes of the scenario YAML file; default 1048576 (1 MiB) */
  size_t max_obstacles;         /**< obstacles, a YAML alias counting once per use; default 1000 */
  size_t max_scene_triangles;   /**< triangles of all obstacles together, a mesh file named twice
                                     counting twice; default 5000000 */
  uint64_t max_mesh_file_bytes; /**< bytes of each mesh file; default 536870912 (512 MiB) */
  int checker; /**< version 2: a tp_checker overriding the scenario's `checker` key; default
                    TP_CHECKER_SCENARIO (another value: TP_ERR_INVALID_ARGUMENT) */
} tp_load_options;

/** Fills *opts with the defaults of `version` 1 or 2 (those tp_scene_load uses), writing only the
 *  fields of that version. */
TP_API int tp_load_options_init(tp_load_options* opts, unsigned int version);
/** tp_scene_load with the caps of *opts (NULL: the defaults). Errors as tp_scene_load's; a cap
 *  exceeded is TP_ERR_INVALID_ARGUMENT (see tp_load_options). On failure *out is NULL. */
TP_API int tp_scene_load_with_options(tp_scene** out, const char* path,
                                      const tp_load_options* opts);
/** tp_scene_load_with_options with `count` overrides of the file's values: keys[i] (dotted,
 *  list elements indexed: "rope_length", "body.thickness", "distance[1]",
 *  "obstacles[0].position") is set to values[i], YAML text ("0.8", "[0.3, 0.7]", "rrtconnect"),
 *  in order, before the file is read, so each is validated as the file's own values are and
 *  errors name the key (an unknown key is TP_ERR_INVALID_ARGUMENT, a malformed key or value
 *  TP_ERR_PARSE). Values that depend on an overridden one are not adjusted (a shorter
 *  rope_length needs a `distance` below it): override them too; such an error lists the
 *  overrides. keys and values may be NULL when count is 0. On failure *out is NULL. */
TP_API int tp_scene_load_with_overrides(tp_scene** out, const char* path,
                                        const tp_load_options* opts, const char* const* keys,
                                        const char* const* values, size_t count);
/** Frees a scene (NULL is a no-op). Paths, flights and tp_scene_with_margin scenes made from it
 *  stay valid (a grown scene shares the loaded obstacles, which live while either scene does). */
TP_API void tp_scene_free(tp_scene* scene);

/** The first rule a state breaks; TP_RULE_VALID when it is free. */
typedef enum tp_state_rule {
  TP_RULE_VALID = 0,
  TP_RULE_NON_FINITE = 1,
  TP_RULE_OUT_OF_BOUNDS = 2,
  TP_RULE_DISTANCE_BELOW_MIN = 3,
  TP_RULE_DISTANCE_ABOVE_MAX = 4,
  TP_RULE_THETA_BELOW_MIN = 5,
  TP_RULE_THETA_ABOVE_MAX = 6,
  TP_RULE_TAUT_ROPE = 7,
  TP_RULE_COLLISION = 8,
  TP_RULE_INSIDE_OBSTACLE = 9
} tp_state_rule;

/** A fixed description of a tp_state_rule. */
TP_API const char* tp_state_rule_string(int rule);
/** The identifier of a tp_state_rule as path JSON, the CLI and the Python package spell it
 *  ("collision"); "unknown" outside the enum. The one source of these names. */
TP_API const char* tp_state_rule_name(int rule);

/** Checks one state (breaking a rule is an outcome, not an error). */
TP_API int tp_scene_check(const tp_scene* scene, const double state[6], int* out_rule);
/** Checks n states [n][6] into out_rules[n]; faster than n single calls. */
TP_API int tp_scene_check_many(const tp_scene* scene, const double* states, size_t n,
                               int* out_rules);

/** What a scene holds (angles in radians). */
typedef struct tp_scene_info {
  double rope_length;
  tp_body_options body; /**< version TP_BODY_OPTIONS_VERSION */
  double bounds_min[3], bounds_max[3];
  tp_formation_limits limits;
  double start[6], goal[6];
  size_t obstacle_count;
  double v_max, a_max; /**< flight limits, m/s and m/s² */
} tp_scene_info;

TP_API int tp_scene_get_info(const tp_scene* scene, tp_scene_info* out);
/** The scenario's name into name[capacity] (NUL-terminated); *required gets strlen + 1. */
TP_API int tp_scene_name(const tp_scene* scene, char* name, size_t capacity, size_t* required);
/** Obstacle `index` in the world frame, with the buffer protocol of tp_body_mesh. */
TP_API int tp_scene_obstacle_mesh(const tp_scene* scene, size_t index, double* vertices_xyz,
                                  size_t vertex_capacity, size_t* vertex_count, int32_t* triangles,
                                  size_t triangle_capacity, size_t* triangle_count);

/** The mesh file of obstacle `index` as the scene loaded it (the scenario's `mesh` key resolved
 *  against the scenario's folder), NUL-terminated into path[capacity]; *required gets
 *  strlen + 1. TP_ERR_INVALID_ARGUMENT for an index past the obstacles. */
TP_API int tp_scene_obstacle_file(const tp_scene* scene, size_t index, char* path, size_t capacity,
                                  size_t* required);

/** What loading did to one obstacle's mesh (tp_scene_obstacle_report). Meshes are sanitised at
 *  load: vertices at the same position are welded, and triangles degenerate once placed (twice
 *  the area at most 1e-10 × the longest edge squared) are dropped. */
typedef struct tp_obstacle_report {
  size_t triangles;         /**< in the scene (tp_scene_obstacle_mesh), after sanitising */
  size_t vertices;          /**< in the scene, after welding */
  size_t triangles_read;    /**< in the mesh file (polygons triangulated) */
  size_t triangles_dropped; /**< degenerate once placed, removed: triangles_read − triangles */
  size_t vertices_welded;   /**< file vertices merged into an earlier one at the same position */
  int closed;               /**< non-zero: a closed surface, so bodies inside it are rejected too */
  double bounds_min[3], bounds_max[3]; /**< the loaded mesh's box, world frame, m */
} tp_obstacle_report;

/** What loading obstacle `index` (scenario order) read, welded and dropped, and its bounds.
 *  TP_ERR_INVALID_ARGUMENT when index is out of range. */
TP_API int tp_scene_obstacle_report(const tp_scene* scene, size_t index, tp_obstacle_report* out);

/* ---- planning ------------------------------------------------------------------------------- */

/** Version 2 appends `cancel`, version 3 `threads`; older structs (without them) are still
 *  accepted everywhere. */
#define TP_PLAN_OPTIONS_VERSION 3

typedef struct tp_plan_options {
  unsigned int version;     /**< TP_PLAN_OPTIONS_VERSION (or 1, 2) */
  const char* algorithm;    /**< "rrt" (default), "rrtconnect", "rrtstar", "informed_rrtstar",
                                 "bitstar", "prm", "lazyprm", "kpiece"; copied during tp_plan */
  double time_limit;        /**< s, > 0; default 10 */
  uint32_t seed;            /**< default 1 */
  int simplify;             /**< non-zero to simplify; default 1 */
  double motion_resolution; /**< m of UAV / rope motion between checked states; default 0.01 */
  double simplify_time;     /**< s; default 1 */
  int override_endpoints;   /**< non-zero: plan from start to goal below, not the scenario's */
  double start[6], goal[6];
  tp_cancel* cancel; /**< version 2; may be NULL: stops the call once requested */
  int threads;       /**< version 3: planners raced, in [0, 256]; 0: one per hardware thread;
                          default 1. Planner i draws from seed + i (wrapping); the path is that of
                          the planner that solved with the fewest collision queries, ties to the
                          lowest i (timing-independent unless the time limit ends a planner that
                          would have won); none solved: planner 0's outcome. With 1 the result is
                          that of `seed` alone. tp_path_seed tells the winner's seed. */
} tp_plan_options;

/** Fills *opts with the library defaults (cancel NULL, threads 1) for `version` 1, 2 or 3,
 *  writing only the fields of that version. */
TP_API int tp_plan_options_init(tp_plan_options* opts, unsigned int version);
/** Fills *opts with what the scene's scenario file asks for (opts->version must be set; a
 *  version-2 struct gets cancel NULL, a version-3 one threads 1). */
TP_API int tp_scene_plan_options(const tp_scene* scene, tp_plan_options* opts);

/** Planning outcomes, reported apart from errors (as OMPL's PlannerStatus). */
typedef enum tp_plan_status {
  TP_PLAN_SOLVED = 0,
  TP_PLAN_APPROXIMATE = 1,
  TP_PLAN_TIMEOUT = 2,
  TP_PLAN_INVALID_START = 3,
  TP_PLAN_INVALID_GOAL = 4
} tp_plan_status;

TP_API const char* tp_plan_status_string(int status);

/** A planning result: its outcome, statistics and (when solved) the formation path. */
typedef struct tp_path tp_path;

/** Plans on `scene` (opts NULL: the scenario's settings). On TP_OK *out_path is a new path
 *  whatever the outcome; read it with tp_path_outcome. Blocks for up to time_limit +
 *  simplify_time seconds, or until opts->cancel is requested: TP_ERR_CANCELLED, *out_path
 *  NULL. */
TP_API int tp_plan(const tp_scene* scene, const tp_plan_options* opts, tp_path** out_path);
/** As tp_plan, but the search also ends once max_checks collision queries were made (counted as
 *  tp_plan_stats.validity_checks, the two endpoint checks included; 0: unlimited, negative:
 *  TP_ERR_INVALID_ARGUMENT), as at its time limit: TP_PLAN_TIMEOUT, or TP_PLAN_APPROXIMATE from
 *  a planner holding a partial path. The planner notices at its next termination check, so the
 *  count may exceed the budget by the queries of one planner iteration (rrt: one extension).
 *  Simplification and the dense re-check of a found path come on top. With a budget and a time
 *  limit the clock does not reach, the outcome is the same at any machine speed. */
TP_API int tp_plan_with_budget(const tp_scene* scene, const tp_plan_options* opts,
                               long long max_checks, tp_path** out_path);
/** Frees a path (NULL is a no-op). Flights flown from it stay valid. */
TP_API void tp_path_free(tp_path* path);
/** A solved path from given formation waypoints formation[n][6] (e.g. a path JSON read back),
 *  after a dense re-check at half of motion_resolution (m), as tp_plan re-checks its own paths;
 *  TP_ERR_INVALID_ARGUMENT names the first waypoint or segment that breaks a rule. */
TP_API int tp_path_from_formation(const tp_scene* scene, const double* formation, size_t n,
                                  double motion_resolution, tp_path** out_path);

/** The outcome (tp_plan_status) and, for invalid start / goal, the rule broken. */
TP_API int tp_path_outcome(const tp_path* path, int* out_status, int* out_failed_rule);

typedef struct tp_plan_stats {
  double planning_time;       /**< s */
  double simplification_time; /**< s */
  long long validity_checks;  /**< FCL queries (plain or grown body) */
  int raw_waypoints;
  int simplification_reverted;
  double uav1_length, uav2_length; /**< m */
} tp_plan_stats;

TP_API int tp_path_stats(const tp_path* path, tp_plan_stats* out);
/** The seed of the search whose path this is: tp_plan_options.seed + the winner's index when
 *  threads raced, else the seed itself (also for tp_path_from_formation: 0). */
TP_API int tp_path_seed(const tp_path* path, uint32_t* out_seed);
/** Waypoints: formation states into out[capacity][6]; *count gets the number of waypoints. */
TP_API int tp_path_formation(const tp_path* path, double* out, size_t capacity, size_t* count);
/** Waypoints of UAV 1 or 2 into out[capacity][3]. */
TP_API int tp_path_uav(const tp_path* path, int uav, double* out, size_t capacity, size_t* count);
/** Writes the path JSON atomically (the file appears complete or not at all). Its keys, units
 *  and provenance (tp_path_provenance_get, tp_version) are listed in docs/outputs.md. */
TP_API int tp_path_save_json(const tp_path* path, const char* file);

#define TP_PATH_PROVENANCE_VERSION 1

/** How a path came to be: what its path JSON records under "provenance" (with tp_version()). */
typedef struct tp_path_provenance {
  unsigned int version; /**< TP_PATH_PROVENANCE_VERSION, set by the caller */
  /** 1: planned (tp_plan, tp_plan_with_budget, tp_fly_plan); 0: made from given waypoints
   *  (tp_path_from_formation), whose planning fields below are unknown: NULL and 0. */
  int planned;
  const char* algorithm; /**< the planner's name (static storage); NULL unless planned */
  unsigned int seed;
  double time_limit;        /**< s */
  int simplify;             /**< 1 when simplification was asked for */
  double simplify_time;     /**< s */
  long long max_checks;     /**< the search's check budget (tp_plan_with_budget); 0: unlimited */
  double motion_resolution; /**< m (known for every path); the dense re-check ran at half of it */
} tp_path_provenance;

/** Fills *out (whose version the caller sets) with how `path` came to be. */
TP_API int tp_path_provenance_get(const tp_path* path, tp_path_provenance* out);

/* ---- trajectories and synchronized execution ------------------------------------------------ */

/** A degree-7 piecewise polynomial in R³ (one UAV's trajectory). Immutable. */
typedef struct tp_trajectory tp_trajectory;

/** The minimum-snap trajectory through waypoints[n][3] (m, every |coordinate| ≤ 1e4) with
 *  durations[n − 1] (s, each in [1e-3, 1e5]): rest at both ends, C⁶ at interior waypoints.
 *  TP_ERR_INVALID_ARGUMENT also when neighbouring durations are so unequal (~1e3:1) that the
 *  solution would miss a waypoint by more than 1e-6 of the largest |coordinate|. */
TP_API int tp_trajectory_create(tp_trajectory** out, const double* waypoints, size_t n,
                                const double* durations);
/** Frees a trajectory (NULL is a no-op). A tp_sync made from it stays valid (it holds copies). */
TP_API void tp_trajectory_free(tp_trajectory* trajectory);
TP_API int tp_trajectory_duration(const tp_trajectory* trajectory, double* out_duration);
/** Derivative `derivative` (0..7) at times[n] (clamped to [0, duration]) into out[n][3]. */
TP_API int tp_trajectory_evaluate(const tp_trajectory* trajectory, const double* times, size_t n,
                                  int derivative, double* out);
/** Segment durations into out[capacity]; *count gets the number of segments. */
TP_API int tp_trajectory_durations(const tp_trajectory* trajectory, double* out, size_t capacity,
                                   size_t* count);

/** The doubles per row of tp_trajectory_pieces: the duration, then 8 coefficients per axis. */
#define TP_TRAJECTORY_PIECE_COLUMNS 25

/** The polynomial pieces (segments) into out[capacity][TP_TRAJECTORY_PIECE_COLUMNS], row-major,
 *  one row per piece in time order: {duration, x0..x7, y0..y7, z0..z7}, where on piece k,
 *  starting at T_k = the sum of the earlier durations, position(t) = Σ_i c_i τ^i per axis with
 *  the local time τ = t − T_k in [0, duration] (s; c_i in m / s^i). *count gets the number of
 *  pieces (tp_trajectory_durations's count), also when the capacity is short (the size query:
 *  capacity 0, out NULL). The Crazyflie uav_trajectories CSV row, less its yaw coefficients. */
TP_API int tp_trajectory_pieces(const tp_trajectory* trajectory, double* out, size_t capacity,
                                size_t* count);

/** Two trajectories on one shared time line, from waypoint lists of equal length n (every
 *  |coordinate| ≤ 1e4 m), with durations allocated from v_max (m/s, in [1e-3, 1e3]) and a_max
 *  (m/s², in [1e-3, 1e4]) and stretched until both respect them (TP_ERR_INVALID_ARGUMENT if a
 *  segment would then last more than 1e5 s). On failure both outputs are NULL. */
TP_API int tp_trajectory_pair_create(tp_trajectory** out_uav1, tp_trajectory** out_uav2,
                                     const double* waypoints1, const double* waypoints2, size_t n,
                                     double v_max, double a_max);

/** UAV2's side of the seed's synchronized execution: finds t with leader(t) = wp1. Keeps the
 *  previous answer as state: one per follower, not shared between threads. */
typedef struct tp_sync tp_sync;

TP_API int tp_sync_create(tp_sync** out, const tp_trajectory* leader, const tp_trajectory* follower,
                          double tolerance);
/** Frees a sync (NULL is a no-op); its trajectories are the caller's and stay valid. */
TP_API void tp_sync_free(tp_sync* sync);
/** *out_time = the t found, out_command = follower(t), *out_exact = 1 if a common root was found
 *  (0: the closest point in time was used, e.g. for a noisy wp1). */
TP_API int tp_sync_lookup(tp_sync* sync, const double leader_waypoint[3], double* out_time,
                          double out_command[3], int* out_exact);

/* ---- model predictive control -----------------------------------------------------------------
 */

#define TP_MPC_OPTIONS_VERSION 1

typedef enum tp_mpc_algorithm {
  TP_MPC_LBFGS = 0,
  TP_MPC_TNEWTON = 1,
  TP_MPC_SLSQP = 2,
  /** Gauss–Newton through a Riccati recursion, box-constrained per stage (the default:
   *  converged in a few steps where the NLopt methods need 100–200 evaluations). It stops
   *  when its step moves no input by more than xtol_rel of the input's bound range; ftol_rel is
   *  unused. */
  TP_MPC_GAUSS_NEWTON = 3
} tp_mpc_algorithm;

/** One UAV's nonlinear MPC. State x = [p(3), v(3), roll, pitch], input u = [T (m/s²),
 *  roll_ref, pitch_ref]. Weights are the diagonals of Q_x, Q_N, Q_u, Q_Δu. */
typedef struct tp_mpc_options {
  unsigned int version; /**< TP_MPC_OPTIONS_VERSION */
  int horizon_steps;    /**< N, in [1, 10000]; default 40 */
  double step;          /**< dt, s, default 0.05 */
  double state_weight[8], terminal_state_weight[8];
  double input_weight[3], input_rate_weight[3];
  double thrust_min, thrust_max;                            /**< m/s² */
  double roll_ref_max, pitch_ref_max;                       /**< rad */
  double separation_weight, separation_min, separation_max; /**< 1/m², m, m (max may be inf) */
  int algorithm;                                            /**< tp_mpc_algorithm */
  double ftol_rel, xtol_rel;
  int max_evaluations; /**< per solve, in [1, 1000000]; default 200 */
  double max_time;     /**< s per solve, in [0, 1e5]; 0 = none */
  /* the model */
  double gravity, drag[3], gain_roll, gain_pitch, tau_roll, tau_pitch;
} tp_mpc_options;

TP_API int tp_mpc_options_init(tp_mpc_options* opts, unsigned int version);

typedef struct tp_mpc tp_mpc;
TP_API int tp_mpc_create(tp_mpc** out, const tp_mpc_options* opts);
/** Frees an MPC (NULL is a no-op). */
TP_API void tp_mpc_free(tp_mpc* mpc);

typedef struct tp_mpc_solution {
  double u0[3];
  double cost;
  int evaluations;
  int nlopt_result;
  double solve_time; /**< s */
} tp_mpc_solution;

/** One solve from x0[8] tracking reference[N + 1][8]; other_uav[N + 1][3] (may be NULL) switches
 *  on the separation penalty. Warm-starts from the previous solve. */
TP_API int tp_mpc_solve(tp_mpc* mpc, const double x0[8], const double* reference,
                        const double* other_uav, tp_mpc_solution* out);
TP_API int tp_mpc_reset(tp_mpc* mpc);

/* ---- flying a plan: trajectories + closed-loop simulation ------------------------------------ */

/** A scene whose V body margins are all grown by `margin` (m): plan in it, fly in the original,
 *  and about `margin` is left for tracking errors. */
TP_API int tp_scene_with_margin(const tp_scene* scene, double margin, tp_scene** out);

/** Version 2 appends `cancel`, version 3 the rope and plant fields; version-1 and -2 structs
 *  (without them) are still accepted everywhere and fly the static rope and nominal plant. */
#define TP_FLY_OPTIONS_VERSION 3

/** The rope a flight simulates (tp_fly_options::rope_model, version 3). */
typedef enum tp_rope_model {
  TP_ROPE_STATIC = 0, /**< massless catenary between the actual UAVs; pulls on neither */
  TP_ROPE_DYNAMIC = 1 /**< lumped-mass chain whose mount forces act on the UAVs */
} tp_rope_model;

/** The UAV a flight simulates (tp_fly_options::plant_model, version 3). */
typedef enum tp_plant_model {
  TP_PLANT_NOMINAL = 0, /**< the MPC's own model: no model mismatch */
  TP_PLANT_SCENARIO = 1 /**< the scenario's `plant:` section (its defaults when absent) */
} tp_plant_model;

typedef void (*tp_progress_fn)(double fraction, void* user);

typedef struct tp_fly_options {
  unsigned int version;   /**< TP_FLY_OPTIONS_VERSION (or 1) */
  double v_max, a_max;    /**< m/s in [1e-3, 1e3], m/s² in [1e-3, 1e4]; tp_scene_fly_options
                               takes the scenario's */
  double tracking_margin; /**< m, in [0, 1]: the flight plan is checked with the body grown by
                               this; default 0.02 */
  /** Hz, Hz, s, Hz: each in (0, 1e5]; control_rate must be 20 (the MPC step), the others whole
   *  multiples (periods) or fractions (rates) of the physics step */
  double physics_rate, control_rate, publish_period, log_rate;
  double position_noise; /**< m, std dev on measured positions, in [0, 10] */
  double wind[3];        /**< m/s², constant, each |component| ≤ 1e3 */
  double wind_gust;      /**< m/s², std dev of gusts, in [0, 1e3] */
  double command_delay;  /**< s, in [0, 1e5] */
  uint32_t seed;
  double hover_after;      /**< s held at the goal after the trajectory ends, in [0, 1e5] */
  int monitor_clearance;   /**< non-zero: log the body's clearance (fcl distance) */
  tp_progress_fn progress; /**< may be NULL; called with the completed fraction */
  void* progress_user;
  tp_cancel* cancel; /**< version 2; may be NULL: stops the call once requested (the progress
                          callback may request it) */
  /* Version 3: the flown rope and UAV. */
  int rope_model;             /**< tp_rope_model; default TP_ROPE_DYNAMIC */
  int plant_model;            /**< tp_plant_model; default TP_PLANT_SCENARIO */
  int monitor_rope;           /**< non-zero (default): monitor the rope at every logged sample (the
                                   tp_flight_rope_* outputs are empty without it) */
  int rope_nodes;             /**< nodes including both mounts, in [3, 1000]; default 20 */
  int rope_substeps;          /**< rope substeps per physics step, in [1, 1000]; default 2 */
  int rope_iterations;        /**< Newton iterations of the link solve per substep, in [1, 100];
                                   default 8 */
  double rope_radius;         /**< m, the monitor's capsule radius of the links, in [0, 1]; default
                                   0.005 */
  double rope_linear_drag;    /**< N·s/m² per metre of rope, in [0, 1e3]; default 1e-3 */
  double rope_quadratic_drag; /**< N·s²/m³ per metre of rope, in [0, 1e3]; default 2.2e-3 */
  double rope_compliance;     /**< m/N, link stretch per newton, in [0, 1]; default 2e-7 */
  /* Version 3: certifying the flight against its rope (tp_flight_certification_get). A flight
   * whose dynamic rope leaves the certified body or touches an obstacle is planned again with
   * every duration stretched by 1 / certify_speed_step and flown again; a static rope is flown
   * once and judged. Versions 1 and 2 take these defaults. */
  int certify_repair;        /**< non-zero (default): repair; 0: fly once and judge. A dynamic
                                  rope without monitor_rope is flown once, never certified */
  int certify_max_rounds;    /**< repair rounds after the first flight, in [0, 50]; default 5 */
  double certify_speed_step; /**< factor on the speed per round, in (0, 1); default 0.8 */
} tp_fly_options;

/** Defaults without disturbance (cancel NULL) for `version` 1, 2 or 3, writing only the fields
 *  of that version. Version 3 defaults to the dynamic rope and the scenario's plant (what
 *  `tetherplan fly` flies, and what NULL options fly); version-1 and -2 structs fly the static
 *  rope and the nominal plant (what those callers always had). */
TP_API int tp_fly_options_init(tp_fly_options* opts, unsigned int version);
/** The scene's flight limits into an initialised *opts. */
TP_API int tp_scene_fly_options(const tp_scene* scene, tp_fly_options* opts);
/** Sets the documented default disturbance: wind (0.3, 0, 0) m/s², 0.2 m/s² gusts, 5 mm
 *  position noise. */
TP_API int tp_fly_options_default_disturbance(tp_fly_options* opts);

/** A flown plan: the synchronized trajectories and the closed-loop log. */
typedef struct tp_flight tp_flight;

/** Builds the trajectories for `path` (solved), repairs them until every densely sampled flown
 *  formation is valid, then simulates both UAVs with one MPC each. When no valid trajectory
 *  could be made, *out is still created: tp_flight_summary says valid = 0 and
 *  tp_flight_problem why. TP_ERR_CANCELLED (and *out NULL) once opts->cancel is requested. */
TP_API int tp_fly(const tp_scene* scene, const tp_path* path, const tp_fly_options* opts,
                  tp_flight** out);
/** The whole pipeline in one call: plans on `scene` with its body grown by
 *  fly_opts->tracking_margin (plan_opts NULL: the scenario's settings; fly_opts NULL: the
 *  tp_fly_options_init defaults with the scenario's flight limits) and, if the path is solved,
 *  flies it as tp_fly does. On TP_OK *out_path is always a new path, whatever the planning
 *  outcome (read it with tp_path_outcome), and *out_flight is a new flight if the path was
 *  solved, else NULL. On error both outputs are NULL. Blocks for the planning time plus the
 *  simulation. The token of fly_opts->cancel or plan_opts->cancel (both may be set only to the
 *  same token: else TP_ERR_INVALID_ARGUMENT) stops the whole pipeline: TP_ERR_CANCELLED. */
TP_API int tp_fly_plan(const tp_scene* scene, const tp_plan_options* plan_opts,
                       const tp_fly_options* fly_opts, tp_path** out_path, tp_flight** out_flight);
/** Frees a flight (NULL is a no-op). Trajectories from tp_flight_trajectory are copies and
 *  stay valid. */
TP_API void tp_flight_free(tp_flight* flight);

typedef struct tp_flight_summary {
  int valid; /**< the trajectories passed the dense check and were flown */
  int refinements, waypoints;
  double flight_time, simulated_time; /**< s */
  int samples;
  double position_error_max[2], position_error_rms[2]; /**< m per UAV */
  double position_error_max_overall, position_error_rms_overall;
  double yaw_error_max, distance_error_max, theta_error_max; /**< rad, m, rad */
  int collisions, taut_samples, rule_violations;
  double min_clearance; /**< m */
  int mpc_solves, mpc_failures;
  double mpc_ms_median, mpc_ms_p99, mpc_ms_max;
  double sync_error_max, sync_error_mean; /**< s */
  double sync_lookup_us_mean;
  double wall_time, real_time_factor;
} tp_flight_summary;

TP_API int tp_flight_summary_get(const tp_flight* flight, tp_flight_summary* out);
/** Why the flight plan is invalid ("" if valid), NUL-terminated into text[capacity]. */
TP_API int tp_flight_problem(const tp_flight* flight, char* text, size_t capacity,
                             size_t* required);
/** A copy of UAV 1's or 2's trajectory (free with tp_trajectory_free). */
TP_API int tp_flight_trajectory(const tp_flight* flight, int uav, tp_trajectory** out);
/** The columns of a log row, comma-separated (the sim.csv header). */
TP_API const char* tp_flight_log_header(void);
/** The log at log_rate into out[capacity_rows][columns]; *rows and *columns get the sizes. */
TP_API int tp_flight_log(const tp_flight* flight, double* out, size_t capacity_rows, size_t* rows,
                         size_t* columns);
/** Writes sim.csv and trajectory.csv (100 Hz) atomically; either path may be NULL. sim.csv's
 *  columns are tp_flight_log_header's followed by tp_flight_rope_log_header's. */
TP_API int tp_flight_write_csv(const tp_flight* flight, const char* sim_csv,
                               const char* trajectory_csv);

/* ---- the flown rope: its summary, log and nodes ---------------------------------------------- */

/** The rope of a flight, over its logged samples (worst values; NaN samples, e.g. a taut rope,
 *  are skipped). All zero / +inf as initialised when the flight did not monitor the rope. */
typedef struct tp_flight_rope_summary {
  int rope_model;           /**< tp_rope_model flown */
  int plant_model;          /**< tp_plant_model flown */
  int monitored;            /**< the rope was monitored (monitor_rope) */
  int nodes;                /**< rope nodes (columns of tp_flight_rope_nodes: 1 + 3·nodes) */
  double clearance_min;     /**< m, the rope links' least clearance (+inf without obstacles) */
  double uav_clearance_min; /**< m, the UAV spheres' least clearance (+inf without obstacles) */
  int rope_collisions, uav_collisions; /**< samples with clearance ≤ 0 */
  double deviation_max;                /**< m, largest node distance from the static catenary */
  double outside_body_max;             /**< m, largest node distance outside the certified body */
  int outside_body_samples;            /**< samples with a node outside the certified body */
  double tension_max[2];               /**< N, largest rope force on UAV1 and UAV2 */
} tp_flight_rope_summary;

TP_API int tp_flight_rope_summary_get(const tp_flight* flight, tp_flight_rope_summary* out);
/** The verdict on a flight against the rope it was flown with (tp_fly_options::certify_*). */
typedef struct tp_flight_certification {
  int certified;       /**< collision-free (UAV bodies, rope links, UAV spheres) with every rope
                            node inside the certified body (the V body grown by tracking_margin)
                            at every monitored sample; 0 when no flight was made */
  double speed_factor; /**< in (0, 1], the factor on v_max of the flight kept: 1 unless repaired */
  int rounds;          /**< repair rounds flown after the first flight */
  double outside_body_max_m;   /**< m, the kept flight's largest node distance outside the
                                    certified body (0 inside) */
  double rope_clearance_min_m; /**< m, the kept flight's least rope clearance */
} tp_flight_certification;

TP_API int tp_flight_certification_get(const tp_flight* flight, tp_flight_certification* out);
/** Why the flight is not certified ("" if it is), NUL-terminated into text[capacity], as
 *  tp_flight_problem. */
TP_API int tp_flight_certification_problem(const tp_flight* flight, char* text, size_t capacity,
                                           size_t* required);
/** The columns of a rope log row, comma-separated: rope_clearance_m, rope_deviation_m,
 *  rope_outside_body_m (0 inside), tension1_n, tension2_n (m, m, m, N, N). */
TP_API const char* tp_flight_rope_log_header(void);
/** The rope monitor's log into out[capacity_rows][columns], row for row with tp_flight_log
 *  (zeros when the rope was not monitored); *rows and *columns get the sizes. */
TP_API int tp_flight_rope_log(const tp_flight* flight, double* out, size_t capacity_rows,
                              size_t* rows, size_t* columns);
/** The rope's nodes at each logged sample into out[capacity_rows][columns]: t (s), then x, y, z
 *  of node 0 (UAV1's mount) … node N − 1 (UAV2's), world frame, m; columns = 1 + 3N (1 and no
 *  rows' nodes when the rope was not monitored). */
TP_API int tp_flight_rope_nodes(const tp_flight* flight, double* out, size_t capacity_rows,
                                size_t* rows, size_t* columns);
/** Writes rope.csv atomically: header t,x0,y0,z0,…,x{N-1},y{N-1},z{N-1}, one row per logged
 *  sample as tp_flight_rope_nodes. TP_ERR_INVALID_ARGUMENT when the rope was not monitored. */
TP_API int tp_flight_write_rope_csv(const tp_flight* flight, const char* rope_csv);

/* ---- introspection --------------------------------------------------------------------------- */

/** The layout of a public struct of this header as the library was compiled, for bindings that
 *  mirror the structs (e.g. Python's ctypes) to check themselves against. `struct_name` is the
 *  typedef name ("tp_catenary"). With field_name NULL, *out_size = sizeof the struct and
 *  *out_offset = 0; otherwise *out_size = sizeof the field (a whole array for an array field)
 *  and *out_offset = its offsetof, in bytes. TP_ERR_INVALID_ARGUMENT names an unknown struct or
 *  field. */
TP_API int tp_struct_layout(const char* struct_name, const char* field_name, size_t* out_size,
                            size_t* out_offset);

#ifdef __cplusplus
}
#endif

#endif /* TETHERPLAN_H */
