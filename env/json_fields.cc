#include "env/json_fields.h"

#include <cmath>
#include <limits>
#include <utility>

#include "core/error.h"

namespace budvln::env::json_fields {

void ReplaceNonFinite(std::string* text) {
  static constexpr std::string_view kTokens[] = {"-Infinity", "Infinity", "NaN"};
  const std::string marker = std::string("\"") + kNonFiniteMarker + "\"";
  std::string out;
  out.reserve(text->size());
  bool in_string = false;
  for (size_t i = 0; i < text->size(); ++i) {
    const char c = (*text)[i];
    if (in_string) {
      out.push_back(c);
      if (c == '\\' && i + 1 < text->size()) {
        out.push_back((*text)[++i]);
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out.push_back(c);
      continue;
    }
    bool replaced = false;
    for (std::string_view token : kTokens) {
      if (text->compare(i, token.size(), token) == 0) {
        out += marker;
        i += token.size() - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out.push_back(c);
  }
  *text = std::move(out);
}

Json Parse(std::string text, const std::string& file) {
  ReplaceNonFinite(&text);
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    Fail("{}: invalid JSON ({})", file, e.what());
  }
}

namespace {
bool IsNonFiniteMarker(const Json& v) {
  return v.is_string() && v.get_ref<const std::string&>() == kNonFiniteMarker;
}
}  // namespace

Where Where::Sub(std::string_view key) const {
  return Where{file, path.empty() ? std::string(key) : path + "." + std::string(key)};
}

void FailAt(const Where& w, std::string_view key, std::string_view problem) {
  if (w.path.empty()) Fail("{}: field '{}': {}", w.file, key, problem);
  Fail("{}: {}: field '{}': {}", w.file, w.path, key, problem);
}

const Json& Field(const Json& obj, std::string_view key, const Where& w) {
  if (!obj.is_object()) FailAt(w, key, "the enclosing value is not an object");
  const auto it = obj.find(key);
  if (it == obj.end()) FailAt(w, key, "missing");
  return *it;
}

double Number(const Json& obj, std::string_view key, const Where& w) {
  const Json& v = Field(obj, key, w);
  if (IsNonFiniteMarker(v)) FailAt(w, key, "not a finite number (NaN or Infinity)");
  if (!v.is_number()) FailAt(w, key, "expected a number, got " + std::string(v.type_name()));
  const double d = v.get<double>();
  if (!std::isfinite(d)) FailAt(w, key, "not a finite number");
  return d;
}

int64_t Int(const Json& obj, std::string_view key, const Where& w) {
  const Json& v = Field(obj, key, w);
  if (!v.is_number_integer()) {
    FailAt(w, key, "expected an integer, got " + std::string(v.type_name()));
  }
  if (v.is_number_unsigned() &&
      v.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
    FailAt(w, key, "integer out of range");
  }
  return v.get<int64_t>();
}

bool Bool(const Json& obj, std::string_view key, const Where& w) {
  const Json& v = Field(obj, key, w);
  if (!v.is_boolean()) FailAt(w, key, "expected a boolean, got " + std::string(v.type_name()));
  return v.get<bool>();
}

std::string String(const Json& obj, std::string_view key, const Where& w) {
  const Json& v = Field(obj, key, w);
  if (!v.is_string()) FailAt(w, key, "expected a string, got " + std::string(v.type_name()));
  return v.get<std::string>();
}

const Json& Array(const Json& obj, std::string_view key, const Where& w) {
  const Json& v = Field(obj, key, w);
  if (!v.is_array()) FailAt(w, key, "expected an array, got " + std::string(v.type_name()));
  return v;
}

template <size_t N>
std::array<double, N> NumbersAt(const Json& v, const Where& w, std::string_view what) {
  const std::string problem = "expected an array of " + std::to_string(N) + " finite numbers";
  if (v.is_array()) {
    for (size_t i = 0; i < v.size(); ++i) {
      if (IsNonFiniteMarker(v[i])) {
        FailAt(w, what, problem + " (element " + std::to_string(i) + " is NaN or Infinity)");
      }
    }
  }
  if (!v.is_array() || v.size() != N) FailAt(w, what, problem);
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) {
    if (!v[i].is_number()) FailAt(w, what, problem);
    out[i] = v[i].get<double>();
    if (!std::isfinite(out[i])) FailAt(w, what, problem + " (element " + std::to_string(i) + ")");
  }
  return out;
}

template <size_t N>
std::array<double, N> Numbers(const Json& obj, std::string_view key, const Where& w) {
  return NumbersAt<N>(Field(obj, key, w), w, key);
}

template std::array<double, 2> Numbers<2>(const Json&, std::string_view, const Where&);
template std::array<double, 3> Numbers<3>(const Json&, std::string_view, const Where&);
template std::array<double, 4> Numbers<4>(const Json&, std::string_view, const Where&);
template std::array<double, 2> NumbersAt<2>(const Json&, const Where&, std::string_view);
template std::array<double, 3> NumbersAt<3>(const Json&, const Where&, std::string_view);

}  // namespace budvln::env::json_fields
