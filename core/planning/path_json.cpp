#include "core/planning/path_json.h"

#include "core/util/atomic_file.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace tetherplan {
namespace {

/// Builds the text of one JSON document: nested objects whose members are separated by a
/// per-object separator, numbers at full precision, non-finite numbers refused.
class JsonWriter {
 public:
  explicit JsonWriter(std::string file) : file_(std::move(file)) {}
  const std::string& text() const { return out_; }

  /// Opens an object (as the member `key` of the enclosing one, or the document when key is
  /// null): "{" + `after_open`, members separated by `separator`.
  void Open(const char* key, const char* after_open, const char* separator) {
    std::string path;
    if (key != nullptr) {
      Key(key);
      path = Field(key) + ".";
    }
    out_ += "{";
    out_ += after_open;
    levels_.push_back({separator, true, std::move(path)});
  }
  /// Closes the innermost object: `before_close` + "}".
  void Close(const char* before_close) {
    levels_.pop_back();
    out_ += before_close;
    out_ += "}";
  }

  void Number(const char* key, double value) {
    Key(key);
    AppendNumber(value, Field(key));
  }
  void Integer(const char* key, long value) {
    Key(key);
    out_ += std::to_string(value);
  }
  void Bool(const char* key, bool value) {
    Key(key);
    out_ += value ? "true" : "false";
  }
  void String(const char* key, const std::string& value) {
    Key(key);
    AppendString(value);
  }
  void Null(const char* key) {
    Key(key);
    out_ += "null";
  }
  /// An array of strings, on one line.
  void Strings(const char* key, const std::vector<const char*>& values) {
    Key(key);
    out_ += "[";
    for (size_t i = 0; i < values.size(); ++i) {
      if (i) out_ += ", ";
      AppendString(values[i]);
    }
    out_ += "]";
  }
  /// An array of rows, one line each.
  template <class V>
  void Rows(const char* key, const std::vector<V>& rows) {
    Key(key);
    const std::string field = Field(key);
    out_ += "[";
    for (size_t i = 0; i < rows.size(); ++i) {
      out_ += i ? ",\n    [" : "\n    [";
      for (int j = 0; j < rows[i].size(); ++j) {
        if (j) out_ += ", ";
        AppendNumber(rows[i][j], field);
      }
      out_ += "]";
    }
    out_ += rows.empty() ? "]" : "\n  ]";
  }

 private:
  struct Level {
    const char* separator;
    bool first;
    std::string path;  // "stats." for the members of "stats"
  };

  std::string Field(const char* key) const { return levels_.back().path + key; }

  void Key(const char* key) {
    Level& level = levels_.back();
    if (!level.first) out_ += level.separator;
    level.first = false;
    AppendString(key);
    out_ += ": ";
  }

  void AppendNumber(double value, const std::string& field) {
    if (!std::isfinite(value)) {
      throw std::runtime_error("WritePathJson: '" + file_ + "': field '" + field +
                               "' is not finite");
    }
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    out_ += buffer;
  }

  void AppendString(const std::string& value) {
    out_ += '"';
    for (const unsigned char c : value) {
      switch (c) {
        case '"':
          out_ += "\\\"";
          break;
        case '\\':
          out_ += "\\\\";
          break;
        case '\n':
          out_ += "\\n";
          break;
        case '\r':
          out_ += "\\r";
          break;
        case '\t':
          out_ += "\\t";
          break;
        default:
          if (c < 0x20) {
            char buffer[8];
            std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
            out_ += buffer;
          } else {
            out_ += static_cast<char>(c);
          }
      }
    }
    out_ += '"';
  }

  std::string file_;
  std::string out_;
  std::vector<Level> levels_;
};

// What made the path; null for what a path checked from given waypoints does not know.
void WriteProvenance(const PathProvenance& provenance, JsonWriter* w) {
  const std::optional<PlanRequest>& request = provenance.request;
  w->Open("provenance", "", ", ");
  w->String("library_version", TETHERPLAN_VERSION_STRING);
  w->String("origin", request ? "planned" : "given_waypoints");
  if (request) {
    w->String("planner", request->algorithm);
    w->Integer("seed", static_cast<long>(request->seed));
    w->Number("time_limit_s", request->time_limit_s);
    w->Bool("simplify", request->simplify);
    w->Number("simplify_time_s", request->simplify_time_s);
    w->Integer("max_checks", request->max_checks);
  } else {
    for (const char* key :
         {"planner", "seed", "time_limit_s", "simplify", "simplify_time_s", "max_checks"}) {
      w->Null(key);
    }
  }
  w->Number("motion_resolution_m", provenance.motion_resolution_m);
  w->Close("");
}

// The units and columns of the arrays (the convention of the whole core and C ABI).
void WriteUnits(JsonWriter* w) {
  w->Open("units", "", ", ");
  w->String("length", "m");
  w->String("angle", "rad");
  w->String("time", "s");
  w->String("frame", "world: the scenario's frame, z up");
  w->Strings("formation_columns", {"x", "y", "z", "yaw", "d", "theta"});
  w->String("formation",
            "x, y, z: midpoint of the two UAVs (m); yaw: heading of UAV1 seen from UAV2, "
            "atan2(y1 - y2, x1 - x2) (rad); d: UAV distance (m); theta: elevation of UAV1 over "
            "UAV2, asin((z1 - z2) / d) (rad)");
  w->Strings("uav_columns", {"x", "y", "z"});
  w->Close("");
}

}  // namespace

void WritePathJson(const std::string& path, const std::string& scenario_name, double rope_length_m,
                   const PlanResult& result) {
  JsonWriter w(path);
  w.Open(nullptr, "\n  ", ",\n  ");
  w.String("scenario", scenario_name);
  w.Number("rope_length", rope_length_m);
  w.String("status", ToString(result.status));
  if (result.status == PlanStatus::kInvalidStart || result.status == PlanStatus::kInvalidGoal) {
    w.String("failed_rule", StateRuleName(result.failed_rule));
    w.String("failed_rule_message", ToString(result.failed_rule));
  }
  w.Rows("formation", result.formation);
  w.Rows("uav1", result.uav1);
  w.Rows("uav2", result.uav2);
  const PlanStats& s = result.stats;
  w.Open("stats", "", ", ");
  w.Number("planning_time_s", s.planning_time_s);
  w.Number("simplification_time_s", s.simplification_time_s);
  w.Integer("validity_checks", s.validity_checks);
  w.Integer("raw_waypoints", s.raw_waypoints);
  w.Bool("simplification_reverted", s.simplification_reverted);
  w.Number("uav1_path_length_m", s.uav1_path_length_m);
  w.Number("uav2_path_length_m", s.uav2_path_length_m);
  w.Close("");
  WriteProvenance(result.provenance, &w);
  WriteUnits(&w);
  w.Close("\n");
  WriteFileAtomically(path, [&](std::ostream& out) { out << w.text() << "\n"; });
}

}  // namespace tetherplan
