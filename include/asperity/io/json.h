#pragma once
/// \file json.h
/// \brief A minimal JSON object writer for reports: keys in insertion order, numbers as
/// "%.9g" (non-finite values as null, JSON has no NaN or Inf), nested objects indented by two
/// spaces per level. Used by the command-line tool and the experiment reports.

#include <cstdint>
#include <string>
#include <vector>

namespace asperity {

class Json {
 public:
  Json& add(const std::string& key, double value);
  Json& add(const std::string& key, int64_t value);
  Json& add(const std::string& key, const std::string& value);
  Json& add(const std::string& key, const Json& object);
  /// The object as text; `indent` spaces before the closing brace (nested objects).
  std::string str(int indent = 0) const;

 private:
  struct Item {
    std::string key;
    std::string scalar;  // serialised value, when object < 0
    int object = -1;     // index into objects_
  };
  std::vector<Item> items_;
  std::vector<Json> objects_;
};

/// `s` as a JSON string literal: quotes, backslashes and control characters escaped.
std::string json_quote(const std::string& s);

}  // namespace asperity
