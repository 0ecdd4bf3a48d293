// Internal to env/ (includes nlohmann/json, a private dependency): typed
// access to JSON fields that names the file and the field path in every
// error, e.g.
//   data/val_seen.json.gz: episodes[3] (episode 17): field 'start_position': expected
//   an array of 3 finite numbers
// Used by the scene sidecar and dataset readers.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace budvln::env::json_fields {

using Json = nlohmann::json;

// Python's json module writes NaN and Infinity as bare tokens, which are not
// JSON. ReplaceNonFinite() turns them (outside strings) into this string, so
// the typed getters can name the field that held them.
inline constexpr const char* kNonFiniteMarker = "__budvln_non_finite__";
void ReplaceNonFinite(std::string* text);

// `text` as JSON (after ReplaceNonFinite). Any failure of the parser, bad
// syntax or a number too large for a double (1e999) alike, is an Error naming
// `file`.
Json Parse(std::string text, const std::string& file);

// Where a value sits: the file and a path within it ("episodes[3] (episode 17)").
struct Where {
  const std::string& file;
  std::string path;
  Where Sub(std::string_view key) const;
};

[[noreturn]] void FailAt(const Where& w, std::string_view key, std::string_view problem);

// The member `key` of object `obj`; Error if `obj` is not an object or lacks it.
const Json& Field(const Json& obj, std::string_view key, const Where& w);
double Number(const Json& obj, std::string_view key, const Where& w);  // finite
int64_t Int(const Json& obj, std::string_view key, const Where& w);
bool Bool(const Json& obj, std::string_view key, const Where& w);
std::string String(const Json& obj, std::string_view key, const Where& w);
// An array of N finite numbers.
template <size_t N>
std::array<double, N> Numbers(const Json& obj, std::string_view key, const Where& w);
// An array (any element type; the caller checks elements).
const Json& Array(const Json& obj, std::string_view key, const Where& w);
// Element checks for arrays: an array of N finite numbers at `v`.
template <size_t N>
std::array<double, N> NumbersAt(const Json& v, const Where& w, std::string_view what);

extern template std::array<double, 2> Numbers<2>(const Json&, std::string_view, const Where&);
extern template std::array<double, 3> Numbers<3>(const Json&, std::string_view, const Where&);
extern template std::array<double, 4> Numbers<4>(const Json&, std::string_view, const Where&);
extern template std::array<double, 2> NumbersAt<2>(const Json&, const Where&, std::string_view);
extern template std::array<double, 3> NumbersAt<3>(const Json&, const Where&, std::string_view);

}  // namespace budvln::env::json_fields
