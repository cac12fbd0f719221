#pragma once
// The one idiom for validating input (in the spirit of Drake's DRAKE_THROW_UNLESS): a
// Validation names the struct or file being checked, and every failed rule throws with a message
// that names the field, the rule and the value, e.g.
//   "SimOptions::physics_rate_hz must be finite and > 0, got -1"
//   "scenario 'a.yaml': key 'rope_length' must be finite and > 0, got 0".
// Validate once per boundary (scenario keys at load, in-code structs at the core entry), and
// before constructing anything that depends on the value.

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tetherplan {

/// A double as the shortest text that reads back to the same value ("0.1", "1e-300", "nan").
std::string FormatValue(double value);

class Validation {
 public:
  /// Throws the exception for `message`; must not return.
  using Thrower = void (*)(const std::string& message);

  /// Field names are written as `prefix + field + suffix`: Validation("SimOptions::") gives
  /// "SimOptions::physics_rate_hz"; Validation("scenario 'a.yaml': key '", "'") gives
  /// "scenario 'a.yaml': key 'rope_length'". Failures throw std::invalid_argument unless another
  /// thrower is given.
  explicit Validation(std::string prefix, std::string suffix = "",
                      Thrower thrower = &ThrowInvalidArgument);

  /// Fails with "<field> must be <rule>, got <value>" unless `ok`.
  void Require(bool ok, std::string_view field, std::string_view rule, double value) const {
    if (!ok)
      Fail(field, std::string("must be ") + std::string(rule) + ", got " + FormatValue(value));
  }
  /// Fails with "<field> must be <rule>" unless `ok` (for values that do not print as a number).
  void Require(bool ok, std::string_view field, std::string_view rule) const {
    if (!ok) Fail(field, "must be " + std::string(rule));
  }

  void Finite(double value, std::string_view field) const {
    Require(std::isfinite(value), field, "finite", value);
  }
  void Positive(double value, std::string_view field) const {
    Require(std::isfinite(value) && value > 0, field, "finite and > 0", value);
  }
  void NonNegative(double value, std::string_view field) const {
    Require(std::isfinite(value) && value >= 0, field, "finite and >= 0", value);
  }
  /// lo <= value <= hi (both finite).
  void InRange(double value, double lo, double hi, std::string_view field) const {
    Require(value >= lo && value <= hi, field,
            "in [" + FormatValue(lo) + ", " + FormatValue(hi) + "]", value);
  }
  /// An integer count or index in [lo, hi].
  void IntInRange(long long value, long long lo, long long hi, std::string_view field) const {
    if (value < lo || value > hi) {
      Fail(field, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "], got " + std::to_string(value));
    }
  }

  /// A copy that writes `field` as `name` (e.g. the struct field "uav_radius_m" as the YAML key
  /// "uav_radius"), so that one validation function serves both boundaries.
  Validation Renamed(std::vector<std::pair<std::string, std::string>> names) const;

  /// Fails with "<field> <problem>".
  [[noreturn]] void Fail(std::string_view field, const std::string& problem) const;

  /// The field's name as messages write it.
  std::string Name(std::string_view field) const;

  [[noreturn]] static void ThrowInvalidArgument(const std::string& message);

 private:
  std::string prefix_;
  std::string suffix_;
  Thrower thrower_;
  std::vector<std::pair<std::string, std::string>> names_;
};

}  // namespace tetherplan
