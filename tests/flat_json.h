#pragma once
// A strict little JSON reader for the tests: it flattens a document into "a/b/c" -> scalar
// text (strings unquoted, numbers as written, array elements by index), so that a test
// reads the value of a key instead of searching the text for a substring.

#include <cctype>
#include <map>
#include <stdexcept>
#include <string>

namespace asperity::test_support {

// Throws on malformed input, so a parse is also a validity check of what a command wrote.
class FlatJson {
 public:
  explicit FlatJson(const std::string& text) : s_(text) {
    value("");
    skip();
    if (i_ != s_.size()) fail("trailing characters");
  }
  bool has(const std::string& key) const { return values_.count(key) > 0; }
  double number(const std::string& key) const {
    const auto it = values_.find(key);
    if (it == values_.end()) throw std::runtime_error("missing key " + key);
    return std::stod(it->second);
  }
  std::string text(const std::string& key) const {
    const auto it = values_.find(key);
    return it == values_.end() ? "" : it->second;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at " + std::to_string(i_));
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  char peek() {
    skip();
    if (i_ >= s_.size()) fail("unexpected end");
    return s_[i_];
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected ") + c);
    ++i_;
  }
  std::string string() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') ++i_;
      if (i_ < s_.size()) out += s_[i_++];
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
  void value(const std::string& path) {
    const char c = peek();
    if (c == '{') {
      ++i_;
      if (peek() == '}') return void(++i_);
      for (;;) {
        const std::string key = string();
        expect(':');
        value(path.empty() ? key : path + "/" + key);
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect('}');
        return;
      }
    }
    if (c == '[') {
      ++i_;
      if (peek() == ']') return void(++i_);
      for (int k = 0;; ++k) {
        value(path + "/" + std::to_string(k));
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect(']');
        return;
      }
    }
    if (c == '"') {
      values_[path] = string();
      return;
    }
    const size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' ||
                              s_[i_] == '+' || s_[i_] == '.'))
      ++i_;
    const std::string token = s_.substr(start, i_ - start);
    if (token.empty()) fail("expected a value");
    if (token != "null" && token != "true" && token != "false") {
      size_t used = 0;
      std::stod(token, &used);
      if (used != token.size()) fail("bad number " + token);
    }
    values_[path] = token;
  }

  std::string s_;  // a copy: the text may be a temporary
  size_t i_ = 0;
  std::map<std::string, std::string> values_;
};

}  // namespace asperity::test_support
