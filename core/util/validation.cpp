#include "core/util/validation.h"

#include <charconv>
#include <cstdlib>
#include <utility>

namespace tetherplan {

std::string FormatValue(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

Validation::Validation(std::string prefix, std::string suffix, Thrower thrower)
    : prefix_(std::move(prefix)), suffix_(std::move(suffix)), thrower_(thrower) {}

Validation Validation::Renamed(std::vector<std::pair<std::string, std::string>> names) const {
  Validation renamed = *this;
  renamed.names_ = std::move(names);
  return renamed;
}

std::string Validation::Name(std::string_view field) const {
  for (const auto& [from, to] : names_) {
    if (from == field) return prefix_ + to + suffix_;
  }
  return prefix_ + std::string(field) + suffix_;
}

void Validation::Fail(std::string_view field, const std::string& problem) const {
  thrower_(Name(field) + " " + problem);
  std::abort();  // a Thrower returned: a bug, and no caller may continue with the bad value
}

void Validation::ThrowInvalidArgument(const std::string& message) {
  throw std::invalid_argument(message);
}

}  // namespace tetherplan
