// The numeric flags' table (options/numeric_flags.h): its parser takes whole tokens in range and
// nothing else, its check agrees with it, its messages have the one form, and README.md's flag
// table shows each flag's valid values as the table says them.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "relief/error.h"
#include "relief/options/numeric_flags.h"

using namespace relief;

namespace {

// The relief::Error message of f(), or "" when it does not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string message(const NumericFlag& f, const std::string& shown) {
  return std::string(f.name) + ": expected " + f.expected() + ", got '" + shown + "'";
}

// Texts just outside the flag's range (none for a side without a bound).
std::vector<std::string> out_of_range_texts(const NumericFlag& f) {
  std::vector<std::string> texts;
  if (f.kind != NumberKind::Real) {
    if (f.min > std::numeric_limits<int64_t>::min()) texts.push_back(numeric_text(f.min - 1));
    texts.push_back(std::to_string(uint64_t(f.max) + 1));
  } else {
    if (std::isfinite(f.low)) texts.push_back(numeric_text(f.low_open ? f.low : f.low - 1));
    if (std::isfinite(f.high)) texts.push_back(numeric_text(f.high_open ? f.high : f.high + 1));
  }
  return texts;
}

// Values a real flag takes: a bound included, 0.5 inside a bound excluded (which is refused,
// above); any finite number where there is no bound.
std::vector<double> real_values_inside(const NumericFlag& f) {
  if (!std::isfinite(f.low) && !std::isfinite(f.high)) return {-3.25, 0, 1e30};
  std::vector<double> values;
  if (std::isfinite(f.low)) values.push_back(f.low_open ? f.low + 0.5 : f.low);
  if (std::isfinite(f.high)) values.push_back(f.high_open ? f.high - 0.5 : f.high);
  return values;
}

}  // namespace

TEST(NumericFlags, TheTableIsWellFormed) {
  std::set<std::string_view> names;
  ASSERT_GE(numeric_flags().size(), 19u);
  for (const NumericFlag& f : numeric_flags()) {
    EXPECT_TRUE(names.insert(f.name).second) << "twice: " << f.name;
    EXPECT_EQ(f.name.substr(0, 2), "--") << f.name;
    EXPECT_FALSE(f.commands.empty()) << f.name;
    EXPECT_FALSE(f.valid.empty()) << f.name;
    EXPECT_EQ(&numeric_flag(f.name), &f);
    if (f.kind == NumberKind::Real) {
      EXPECT_LT(f.low, f.high) << f.name;
    } else {
      EXPECT_LE(f.min, f.max) << f.name;
    }
  }
  EXPECT_THROW(numeric_flag("--no-such-flag"), std::logic_error);
}

TEST(NumericFlags, MessagesHaveTheOneForm) {
  EXPECT_EQ(error_of([] { parse_real_flag("--displacement-scale", "nan", true); }),
            "--displacement-scale: expected a finite number, got 'nan'");
  EXPECT_EQ(error_of([] { parse_integer_flag("--spp", "0"); }), "--spp: expected an integer from 1 to 2147483647, got '0'");
  EXPECT_EQ(error_of([] { parse_real_flag("--fov", "180", true); }),
            "--fov: expected a finite number >= 0 and < 180, got '180'");
  EXPECT_EQ(error_of([] { parse_real_flag("--displacement-rate", "0", true); }),
            "--displacement-rate: expected a finite number > 0, got '0'");
  EXPECT_EQ(error_of([] { parse_integer_flag("--displacement-budget", "lots"); }),
            "--displacement-budget: expected a byte count from 1 to 9223372036854775807 (K, M, G suffixes), got 'lots'");
  EXPECT_EQ(error_of([] { parse_integer_flag("--width", "16385"); }), "--width: expected an integer from 1 to 16384, got '16385'");
}

TEST(NumericFlags, EveryFlagRefusesNonNumbersAndValuesOutOfRange) {
  for (const NumericFlag& f : numeric_flags()) {
    std::vector<std::string> bad = {"nan", "inf", "-inf", "12abc", "", " 1", "1 ", "0x10", "1,5", "--1", "+", "one"};
    for (const std::string& t : out_of_range_texts(f)) bad.push_back(t);
    for (const std::string& text : bad) {
      const std::string got = f.kind == NumberKind::Real
                                  ? error_of([&] { parse_real_flag(f.name, text, true); })
                                  : error_of([&] { parse_integer_flag(f.name, text); });
      EXPECT_EQ(got, message(f, text)) << f.name << " '" << text << "'";
      if (f.kind == NumberKind::Real)  // the same in double precision
        EXPECT_EQ(error_of([&] { parse_real_flag(f.name, text, false); }), message(f, text)) << f.name;
    }
  }
}

TEST(NumericFlags, EveryFlagTakesItsRangeEdgesAndAValueInside) {
  for (const NumericFlag& f : numeric_flags()) {
    if (f.kind == NumberKind::Real) {
      const std::vector<double> good = real_values_inside(f);
      for (double v : good) {
        EXPECT_EQ(parse_real_flag(f.name, numeric_text(v), true), double(float(v))) << f.name << " " << v;
        EXPECT_EQ(parse_real_flag(f.name, numeric_text(v), false), v) << f.name << " " << v;
        EXPECT_EQ(check_real_flag(f.name, v, false), v) << f.name;
      }
      const double inside = good.front();
      EXPECT_EQ(parse_real_flag(f.name, "+" + numeric_text(std::abs(inside)), false), std::abs(inside))
          << f.name << ": a leading + is taken";
    } else {
      for (int64_t v : {f.min, f.max, f.min + (f.max - f.min) / 2}) {
        EXPECT_EQ(parse_integer_flag(f.name, numeric_text(v)), v) << f.name;
        if (f.kind == NumberKind::Integer)  // (a byte count is digits and a suffix only, as before the table)
          EXPECT_EQ(parse_integer_flag(f.name, "+" + numeric_text(v)), v) << f.name;
        EXPECT_EQ(check_integer_flag(f.name, v), v) << f.name;
      }
    }
  }
}

TEST(NumericFlags, RealsAreCheckedAsTheFieldStoresThem) {
  // 1e39 is a finite double but not a finite float; 1e-50 is a positive double but 0 as a float.
  EXPECT_EQ(error_of([] { parse_real_flag("--bump-scale", "1e39", true); }), "--bump-scale: expected a finite number, got '1e39'");
  EXPECT_EQ(parse_real_flag("--checkpoint-every", "1e39", false), 1e39);
  EXPECT_NE(error_of([] { parse_real_flag("--displacement-rate", "1e-50", true); }), "");
  EXPECT_EQ(parse_real_flag("--displacement-rate", "1e-50", false), 1e-50);
  EXPECT_NE(error_of([] { check_real_flag("--displacement-rate", 1e-50, true); }), "");
  EXPECT_NE(error_of([] { parse_real_flag("--exposure", "1e999", false); }), "");
  EXPECT_EQ(parse_real_flag("--exposure", "-1.5e1", true), -15.0);
  EXPECT_EQ(parse_real_flag("--exposure", ".5", true), 0.5);
  EXPECT_EQ(parse_numeric_flag<float>("--fov", "0"), 0.f);
  EXPECT_EQ(parse_numeric_flag<double>("--checkpoint-every", "2.5"), 2.5);
}

TEST(NumericFlags, ByteCountsTakeKMGSuffixes) {
  EXPECT_EQ(parse_integer_flag("--displacement-budget", "2G"), int64_t(1) << 31);
  EXPECT_EQ(parse_integer_flag("--displacement-budget", "512m"), int64_t(512) << 20);
  EXPECT_EQ(parse_integer_flag("--max-buffer-bytes", "3k"), 3072);
  EXPECT_EQ(parse_integer_flag("--max-buffer-bytes", "1073741824"), int64_t(1) << 30);
  EXPECT_EQ(parse_integer_flag("--max-buffer-bytes", "8589934591G"), std::numeric_limits<int64_t>::max() - ((int64_t(1) << 30) - 1));
  for (const char* bad : {"8589934592G", "0K", "-1K", "K", "1KB", "1T", "1.5G", "+1G"})
    EXPECT_EQ(error_of([&] { parse_integer_flag("--max-buffer-bytes", bad); }), message(numeric_flag("--max-buffer-bytes"), bad));
}

TEST(NumericFlags, ChecksOfParsedValuesShowTheCallersSpelling) {
  EXPECT_EQ(error_of([] { check_integer_flag("--spp", 0); }), "--spp: expected an integer from 1 to 2147483647, got '0'");
  EXPECT_EQ(error_of([] { check_real_flag("--fov", 180.0, true, "180.0"); }),
            "--fov: expected a finite number >= 0 and < 180, got '180.0'");
  EXPECT_EQ(error_of([] { check_real_flag("--bump-scale", NAN, true); }), "--bump-scale: expected a finite number, got 'nan'");
  EXPECT_EQ(error_of([] { check_numeric_flag("--max-triangles", std::numeric_limits<uint64_t>::max()); }),
            "--max-triangles: expected an integer from 1 to 9223372036854775807, got '18446744073709551615'");
  EXPECT_EQ(error_of([] { check_numeric_flag("--threads", -1); }), "--threads: expected an integer from 0 to 2147483647, got '-1'");
  EXPECT_EQ(error_of([] { check_numeric_flag("--seed", int64_t(7)); }), "");
  EXPECT_EQ(error_of([] { check_numeric_flag("--exposure", 1e39); }), "");  // a double field holds it
  EXPECT_NE(error_of([] { check_numeric_flag("--exposure", float(1e39)); }), "");
}

TEST(NumericFlags, AFieldTypeThatCannotHoldTheRangeIsAProgrammingError) {
  EXPECT_THROW(parse_numeric_flag<int>("--max-image-pixels", "5"), std::logic_error);   // range up to 2^63-1
  EXPECT_THROW(parse_numeric_flag<uint32_t>("--seed", "5"), std::logic_error);
  EXPECT_THROW(check_numeric_flag("--max-triangles", int32_t(5)), std::logic_error);
  EXPECT_THROW(parse_numeric_flag<float>("--spp", "5"), std::logic_error);              // an integer flag
  EXPECT_THROW(parse_numeric_flag<int>("--exposure", "5"), std::logic_error);           // a real flag
  EXPECT_EQ(parse_numeric_flag<int>("--max-image-dimension", "5"), 5);
  EXPECT_EQ(parse_numeric_flag<uint64_t>("--seed", "9223372036854775807"), uint64_t(std::numeric_limits<int64_t>::max()));
}

TEST(NumericFlags, UsedByNamesWholeSubcommands) {
  EXPECT_TRUE(numeric_flag("--spp").used_by("render"));
  EXPECT_TRUE(numeric_flag("--spp").used_by("furnace"));
  EXPECT_FALSE(numeric_flag("--spp").used_by("merge"));
  EXPECT_FALSE(numeric_flag("--spp").used_by("furn"));
  EXPECT_TRUE(numeric_flag("--max-triangles").used_by("tangents"));
  EXPECT_TRUE(numeric_flag("--exposure").used_by("merge"));
  EXPECT_FALSE(numeric_flag("--strength").used_by("render"));
}

// --- README.md ---------------------------------------------------------------------------------

namespace {

// The cells of a Markdown table row, trimmed ("\|" inside a cell is a literal bar).
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string cell;
  for (size_t i = 1; i < row.size(); ++i) {  // after the leading '|'
    if (row[i] == '\\' && i + 1 < row.size() && row[i + 1] == '|') {
      cell += '|';
      ++i;
    } else if (row[i] == '|') {
      const size_t b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
      out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return out;
}

struct ReadmeRow {
  std::vector<std::string> flags;  // "--width", "--height"
  std::string valid;
};

// The rows of the table under "### Flags of `relief render`".
std::vector<ReadmeRow> readme_render_flags() {
  std::ifstream in(RELIEF_README);
  EXPECT_TRUE(in) << "cannot read " << RELIEF_README;
  std::vector<ReadmeRow> rows;
  bool in_section = false;
  int valid_column = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("### Flags of `relief render`", 0) == 0) {
      in_section = true;
      continue;
    }
    if (!in_section) continue;
    if (line.rfind("#", 0) == 0) break;
    if (line.rfind("|", 0) != 0) {
      if (valid_column >= 0) break;  // the table ended
      continue;
    }
    const std::vector<std::string> c = cells(line);
    if (valid_column < 0) {  // the header
      for (size_t i = 0; i < c.size(); ++i)
        if (c[i] == "valid values") valid_column = int(i);
      EXPECT_GE(valid_column, 0) << "no \"valid values\" column in: " << line;
      if (valid_column < 0) return rows;
      continue;
    }
    if (c.empty() || c[0].rfind("---", 0) == 0) continue;
    ReadmeRow row;
    static const std::regex flag_re("`(-[a-z], )?(--[a-z0-9-]+)");
    for (std::sregex_iterator it(c[0].begin(), c[0].end(), flag_re), end; it != end; ++it) row.flags.push_back((*it)[2]);
    EXPECT_GT(int(c.size()), valid_column) << line;
    if (int(c.size()) > valid_column) row.valid = c[size_t(valid_column)];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(NumericFlags, ReadmeShowsEachRenderFlagsValidValuesAsTheTableSaysThem) {
  const std::vector<ReadmeRow> rows = readme_render_flags();
  ASSERT_GT(rows.size(), 20u);
  std::set<std::string> documented;
  for (const ReadmeRow& row : rows)
    for (const std::string& name : row.flags) {
      documented.insert(name);
      for (const NumericFlag& f : numeric_flags())
        if (f.name == name && f.used_by("render"))
          EXPECT_EQ(row.valid, f.valid) << name << ": README.md's \"valid values\" differs from options/numeric_flags.cpp";
    }
  int render_flags = 0;
  for (const NumericFlag& f : numeric_flags()) {
    if (!f.used_by("render")) continue;
    ++render_flags;
    EXPECT_TRUE(documented.count(std::string(f.name))) << f.name << " is not in README.md's table of `relief render` flags";
  }
  EXPECT_GE(render_flags, 18);
  EXPECT_TRUE(documented.count("--aov")) << "the README parser found the non-numeric rows too";
}
