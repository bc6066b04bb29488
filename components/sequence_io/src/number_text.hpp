#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace tipflow::sequence_io::detail {

// Shortest text that reads back to exactly the same double (std::to_chars),
// with a ".0" before a bare exponent so YAML 1.1 readers see a float.
std::string format_double(double value);

// The whole of `text` as a number (an optional leading '+' is allowed);
// nullopt when it is not one. "nan" and "inf" parse; callers check finiteness.
std::optional<double> parse_double(std::string_view text);

// An integer written as digits, or as a number with an integral value such
// as "640.0"; nullopt otherwise or when it does not fit an int.
std::optional<int> parse_int(std::string_view text);

// `text` without leading and trailing spaces and tabs.
std::string_view trim(std::string_view text);

}  // namespace tipflow::sequence_io::detail
