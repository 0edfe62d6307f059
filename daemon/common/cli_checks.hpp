// Checks for command-line numbers (CLI11 validators): a duration or a count that is negative, NaN or infinite
// is refused at start with the option's value and the reason, never silently ignored.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace juggler::cli {

//! A finite number >= 0 ("nan", "inf", "-3" are refused).
inline CLI::Validator non_negative_finite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && std::isfinite(v) && v >= 0) return "";
        } catch (const std::exception&) {
        }
        return "'" + text + "' is not a finite number >= 0";
      },
      "FINITE>=0", "non_negative_finite");
}

}  // namespace juggler::cli
