// C entry points for the flown rope of a flight: the rope monitor's summary and log, the rope's
// nodes at every logged sample, rope.csv, and the flight's certification against its rope.

#include "capi/conversions.h"
#include "capi/firewall.h"
#include "capi/handles.h"
#include "core/execution/rope_log.h"
#include "core/util/atomic_file.h"

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::ToC;
using tetherplan::capi::WriteText;

extern "C" {

TP_API int tp_flight_rope_summary_get(const tp_flight* flight, tp_flight_rope_summary* out) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    RequireNonNull(out, "out");
    const tetherplan::RopeSummary& s = flight->sim.summary.rope;
    tp_flight_rope_summary r{};
    r.rope_model = ToC(flight->rope_model);
    r.plant_model = ToC(flight->plant_model);
    r.monitored = flight->monitor_rope ? 1 : 0;
    r.nodes = tetherplan::RopeNodeCount(flight->sim.rows);
    r.clearance_min = s.clearance_min_m;
    r.uav_clearance_min = s.uav_clearance_min_m;
    r.rope_collisions = s.rope_collisions;
    r.uav_collisions = s.uav_collisions;
    r.deviation_max = s.deviation_max_m;
    r.outside_body_max = s.outside_body_max_m;
    r.outside_body_samples = s.outside_body_samples;
    for (int i = 0; i < 2; ++i) r.tension_max[i] = s.tension_max_n[i];
    *out = r;
    return TP_OK;
  });
}

TP_API const char* tp_flight_rope_log_header(void) { return tetherplan::RopeLogHeader(); }

TP_API int tp_flight_rope_log(const tp_flight* flight, double* out, size_t capacity_rows,
                              size_t* rows, size_t* columns) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    constexpr size_t kColumns = tetherplan::kRopeLogColumns;
    if (columns != nullptr) *columns = kColumns;
    const auto& log = flight->sim.rows;
    RequireCapacity(log.size(), capacity_rows, rows, "out");
    if (!log.empty()) RequireNonNull(out, "out");
    for (size_t i = 0; i < log.size(); ++i) {
      const auto values = tetherplan::RopeLogValues(log[i].rope);
      std::copy(values.begin(), values.end(), out + kColumns * i);
    }
    return TP_OK;
  });
}

TP_API int tp_flight_rope_nodes(const tp_flight* flight, double* out, size_t capacity_rows,
                                size_t* rows, size_t* columns) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    const auto& log = flight->sim.rows;
    const size_t width = 1 + 3 * static_cast<size_t>(tetherplan::RopeNodeCount(log));
    if (columns != nullptr) *columns = width;
    RequireCapacity(log.size(), capacity_rows, rows, "out");
    if (!log.empty()) RequireNonNull(out, "out");
    for (size_t i = 0; i < log.size(); ++i) {
      double* row = out + width * i;
      *row++ = log[i].t_s;
      for (const Eigen::Vector3d& p : log[i].rope_nodes_world) {
        row = std::copy(p.data(), p.data() + 3, row);
      }
    }
    return TP_OK;
  });
}

TP_API int tp_flight_write_rope_csv(const tp_flight* flight, const char* rope_csv) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    RequireNonNull(rope_csv, "rope_csv");
    if (!flight->monitor_rope) {
      throw Error(TP_ERR_INVALID_ARGUMENT, "the flight did not monitor the rope (monitor_rope)");
    }
    try {
      tetherplan::WriteFileAtomically(
          rope_csv, [&](std::ostream& out) { tetherplan::WriteRopeCsv(flight->sim, out); });
    } catch (const std::runtime_error& e) {
      throw Error(TP_ERR_IO, e.what());
    }
    return TP_OK;
  });
}

TP_API int tp_flight_certification_get(const tp_flight* flight, tp_flight_certification* out) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    RequireNonNull(out, "out");
    const tetherplan::RopeCertification& c = flight->certification;
    tp_flight_certification r{};
    r.certified = c.certified ? 1 : 0;
    r.speed_factor = c.speed_factor;
    r.rounds = c.rounds;
    r.outside_body_max_m = c.outside_body_max_m;
    r.rope_clearance_min_m = c.rope_clearance_min_m;
    *out = r;
    return TP_OK;
  });
}

TP_API int tp_flight_certification_problem(const tp_flight* flight, char* text, size_t capacity,
                                           size_t* required) {
  return Guard(__func__, [&] {
    RequireNonNull(flight, "flight");
    WriteText(flight->certification.problem, text, capacity, required);
    return TP_OK;
  });
}

}  // extern "C"
