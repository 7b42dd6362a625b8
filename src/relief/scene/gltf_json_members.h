// Member types of the glTF extensions relief implements, checked on the JSON itself: tinygltf's
// generic values drop nulls and empty arrays or objects and cut integers to 32 bits, so there a
// wrong value can look absent or like another one. Each wrong_* returns "KEY is VALUE, not WHAT"
// when object[key] is present and wrong, else "". Private to src/relief/scene/ (the glTF loader
// and gltf_material_extensions.*).
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

namespace relief::scene_detail {

using nlohmann::json;

// A JSON value in a message: as written, shortened.
inline std::string json_shown(const json& v) {
  std::string text = v.dump(-1, ' ', false, json::error_handler_t::replace);
  return text.size() <= 40 ? text : text.substr(0, 37) + "...";
}

inline bool finite_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

// glTF ids and set indices: JSON integers (not 1.0, which tinygltf reads as absent) >= 0.
inline bool unsigned_integer(const json& v) { return v.is_number_unsigned() || (v.is_number_integer() && v.get<int64_t>() >= 0); }

template <typename Ok>
inline std::string member_problem(const json& object, const char* key, const std::string& what, Ok ok) {
  auto it = object.find(key);
  if (it == object.end() || ok(*it)) return {};
  return std::string(key) + " is " + json_shown(*it) + ", not " + what;
}

inline std::string wrong_number(const json& o, const char* key) { return member_problem(o, key, "a finite number", finite_number); }
inline std::string wrong_index(const json& o, const char* key) {
  return member_problem(o, key, "a non-negative integer", unsigned_integer);
}
inline std::string wrong_string(const json& o, const char* key) {
  return member_problem(o, key, "a string", [](const json& v) { return v.is_string(); });
}
inline std::string wrong_object(const json& o, const char* key) {
  return member_problem(o, key, "an object", [](const json& v) { return v.is_object(); });
}
inline std::string wrong_numbers(const json& o, const char* key, size_t n) {
  static const char* const count[] = {"zero", "one", "two", "three", "four"};
  return member_problem(o, key, std::string(count[n]) + " finite numbers", [n](const json& v) {
    return v.is_array() && v.size() == n && std::all_of(v.begin(), v.end(), finite_number);
  });
}

inline std::string first_problem(std::initializer_list<std::string> problems) {
  for (const std::string& p : problems)
    if (!p.empty()) return p;
  return {};
}

}  // namespace relief::scene_detail
