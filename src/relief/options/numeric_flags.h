// Every flag of every subcommand that takes a number, in one table: its kind, its range and the
// text README.md shows for its valid values; and the one parser and the one check they all go
// through. The CLI parses each such flag's text here (the whole token; a real must be finite), the
// Python module checks each numeric keyword here, and the tools check their options' numbers here,
// so a value is refused with the same one-line message wherever it comes from:
//   "--spp: expected an integer from 1 to 2147483647, got '0'"
//   "--displacement-scale: expected a finite number, got 'nan'"
// Below tools/ and cli/: this folder may include scene/, image/, math/ and error.h only.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace relief {

enum class NumberKind {
  Integer,    // decimal digits, optionally signed
  Real,       // a finite decimal number (no nan, no inf)
  ByteCount,  // decimal digits with an optional K, M or G suffix (powers of 1024)
};

struct NumericFlag {
  std::string_view name;      // "--spp"
  std::string_view commands;  // the subcommands that take it, space-separated: "render furnace"
  NumberKind kind = NumberKind::Integer;
  // Integer and ByteCount: min..max, both included.
  int64_t min = 0, max = 0;
  // Real: finite, and above `low` (`low_open`: strictly) and below `high` (`high_open`: strictly);
  // an infinite bound is no bound.
  double low = -INFINITY, high = INFINITY;
  bool low_open = false, high_open = false;
  std::string_view valid;  // README.md's "valid values" cell
  // The range as the error says it, after "expected ": "an integer from 1 to 16384", "a finite
  // number > 0", "a byte count from 1 to ... (K/M/G suffixes)".
  std::string expected() const;
  // Whether `command` ("render") takes this flag.
  bool used_by(std::string_view command) const;
};

// The table, in the order of `relief render --help` and then the other subcommands' own flags.
std::span<const NumericFlag> numeric_flags();
// The row of `name` ("--spp"); std::logic_error for a name not in the table (a programming error).
const NumericFlag& numeric_flag(std::string_view name);

// Throws relief::Error("NAME: expected RANGE, got 'SHOWN'").
[[noreturn]] void reject_numeric_flag(const NumericFlag& flag, std::string_view shown);

// Parses the whole of `text` as flag `name`'s value and checks its range; relief::Error otherwise.
// Integer and ByteCount flags:
int64_t parse_integer_flag(std::string_view name, std::string_view text);
// Real flags; `single`: the value is stored as a float, so it is rounded to float before the range
// check (1e39 is not a finite float, 1e-50 as a float is 0).
double parse_real_flag(std::string_view name, std::string_view text, bool single);

// The same checks on a value parsed already (Python's numbers, the tools' option structs): returns
// the value (a real rounded to float when `single`). `shown` is the value as the message shows it
// (the caller's own spelling, e.g. Python's str()); empty: the value formatted here.
int64_t check_integer_flag(std::string_view name, int64_t value, std::string_view shown = {});
double check_real_flag(std::string_view name, double value, bool single, std::string_view shown = {});

// A value as the messages and --help show it: decimal, and reals in their shortest round-trip form.
std::string numeric_text(int64_t value);
std::string numeric_text(double value);

// The typed front ends, for a field of type T (int, int64_t, uint64_t, float, double). A table
// range the field cannot hold is a std::logic_error (found by the first test that sets the flag).
template <class T>
T parse_numeric_flag(std::string_view name, std::string_view text);
template <class T>
void check_numeric_flag(std::string_view name, T value, std::string_view shown = {});

namespace numeric_flag_detail {
// The row of `name`, checked to fit an integer field of `lowest`..`highest`.
void require_fits(std::string_view name, int64_t lowest, uint64_t highest);
}  // namespace numeric_flag_detail

template <class T>
T parse_numeric_flag(std::string_view name, std::string_view text) {
  if constexpr (std::is_floating_point_v<T>) {
    return T(parse_real_flag(name, text, std::is_same_v<T, float>));
  } else {
    static_assert(std::is_integral_v<T> && sizeof(T) <= 8);
    numeric_flag_detail::require_fits(name, int64_t(std::numeric_limits<T>::lowest()),
                                      uint64_t(std::numeric_limits<T>::max()));
    return T(parse_integer_flag(name, text));
  }
}

template <class T>
void check_numeric_flag(std::string_view name, T value, std::string_view shown) {
  if constexpr (std::is_floating_point_v<T>) {
    check_real_flag(name, double(value), std::is_same_v<T, float>, shown);
  } else {
    static_assert(std::is_integral_v<T> && sizeof(T) <= 8);
    numeric_flag_detail::require_fits(name, int64_t(std::numeric_limits<T>::lowest()),
                                      uint64_t(std::numeric_limits<T>::max()));
    // An unsigned value past int64 is past every range of the table.
    if (std::is_unsigned_v<T> && uint64_t(value) > uint64_t(std::numeric_limits<int64_t>::max()))
      reject_numeric_flag(numeric_flag(name), shown.empty() ? std::to_string(value) : std::string(shown));
    check_integer_flag(name, int64_t(value), shown);
  }
}

}  // namespace relief
