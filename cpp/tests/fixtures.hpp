// cpp/tests/fixtures.hpp — the one fixture file of both test suites,
// tests/fixtures/models.json (samples, out-of-domain values, the solver's
// cameras and golden values of every model; tests/camera_samples.py reads it
// for Python), parsed once at first use.
//
// The reader is the small recursive-descent parser below rather than a JSON
// library (no new dependency) or a header generated at configure time (CMake's
// string(JSON) would need a re-configure on every edit and prints numbers back
// through its own formatting): the file is read at run time, so an edited
// fixture needs no rebuild, and numbers go through std::from_chars, so each
// reads back as exactly the double Python's json wrote. It takes the JSON that
// Python's json module writes: objects, arrays, strings, numbers, true, false,
// null, and NaN, Infinity and -Infinity for the non-finite values.
#pragma once

#include <charconv>
#include <cstddef>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#ifndef CONICA_TEST_FIXTURES
#error "CONICA_TEST_FIXTURES must name tests/fixtures/models.json (cpp/tests/CMakeLists.txt sets it)"
#endif

namespace conica_test::fixtures {

/// A JSON value; `where` is its path in the file, for error messages.
class Json {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };

  Kind kind = Kind::kNull;
  std::string where;

  bool has(const std::string& key) const {
    for (const auto& member : members_) {
      if (member.first == key) return true;
    }
    return false;
  }
  const Json& operator[](const std::string& key) const {
    expect(Kind::kObject, "an object");
    for (const auto& member : members_) {
      if (member.first == key) return member.second;
    }
    throw std::runtime_error(std::string(CONICA_TEST_FIXTURES) + ": " + where + " has no \"" + key + "\"");
  }
  const Json& operator[](std::size_t i) const {
    expect(Kind::kArray, "an array");
    if (i >= items_.size()) {
      throw std::runtime_error(std::string(CONICA_TEST_FIXTURES) + ": " + where + " has no item " + std::to_string(i));
    }
    return items_[i];
  }
  std::size_t size() const {
    expect(Kind::kArray, "an array");
    return items_.size();
  }
  const std::vector<std::pair<std::string, Json>>& members() const {
    expect(Kind::kObject, "an object");
    return members_;
  }
  double number() const {
    expect(Kind::kNumber, "a number");
    return number_;
  }
  int integer() const {
    const double v = number();
    if (v != static_cast<int>(v)) {
      throw std::runtime_error(std::string(CONICA_TEST_FIXTURES) + ": " + where + " is not a whole number");
    }
    return static_cast<int>(v);
  }
  bool boolean() const {
    expect(Kind::kBool, "true or false");
    return boolean_;
  }
  const std::string& string() const {
    expect(Kind::kString, "a string");
    return string_;
  }
  std::vector<double> numbers() const {
    std::vector<double> out;
    for (std::size_t i = 0; i < size(); ++i) out.push_back(items_[i].number());
    return out;
  }
  std::vector<std::string> strings() const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < size(); ++i) out.push_back(items_[i].string());
    return out;
  }

 private:
  friend class Parser;
  void expect(Kind k, const char* what) const {
    if (kind != k) throw std::runtime_error(std::string(CONICA_TEST_FIXTURES) + ": " + where + " is not " + what);
  }
  double number_ = 0;
  bool boolean_ = false;
  std::string string_;
  std::vector<Json> items_;
  std::vector<std::pair<std::string, Json>> members_;
};

/// Parses one JSON document (see the header comment for what it accepts).
class Parser {
 public:
  explicit Parser(std::string text) : text_(std::move(text)) {}

  Json document() {
    Json out = value("");
    skip_space();
    if (pos_ != text_.size()) fail("text after the document");
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    int line = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size(); ++i) line += text_[i] == '\n';
    throw std::runtime_error(std::string(CONICA_TEST_FIXTURES) + ":" + std::to_string(line) + ": " + what);
  }
  void skip_space() {
    while (pos_ < text_.size() && std::string_view(" \n\r\t").find(text_[pos_]) != std::string_view::npos) ++pos_;
  }
  bool consume(const std::string& word) {
    if (text_.compare(pos_, word.size(), word) != 0) return false;
    pos_ += word.size();
    return true;
  }
  void require(char c) {
    skip_space();
    if (pos_ >= text_.size() || text_[pos_] != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }

  Json value(const std::string& where) {
    skip_space();
    if (pos_ >= text_.size()) fail("unexpected end of the file");
    Json v;
    v.where = where.empty() ? "the document" : where;
    const char c = text_[pos_];
    if (c == '{') {
      v.kind = Json::Kind::kObject;
      ++pos_;
      skip_space();
      if (consume("}")) return v;
      do {
        skip_space();
        const std::string key = string_literal();
        require(':');
        v.members_.emplace_back(key, value(where.empty() ? key : where + "." + key));
        skip_space();
      } while (consume(","));
      require('}');
    } else if (c == '[') {
      v.kind = Json::Kind::kArray;
      ++pos_;
      skip_space();
      if (consume("]")) return v;
      do {
        v.items_.push_back(value(where + "[" + std::to_string(v.items_.size()) + "]"));
        skip_space();
      } while (consume(","));
      require(']');
    } else if (c == '"') {
      v.kind = Json::Kind::kString;
      v.string_ = string_literal();
    } else if (consume("true")) {
      v.kind = Json::Kind::kBool;
      v.boolean_ = true;
    } else if (consume("false")) {
      v.kind = Json::Kind::kBool;
    } else if (consume("null")) {
      v.kind = Json::Kind::kNull;
    } else {
      v.kind = Json::Kind::kNumber;
      v.number_ = number_literal();
    }
    return v;
  }

  std::string string_literal() {
    if (pos_ >= text_.size() || text_[pos_] != '"') fail("expected a string");
    ++pos_;
    std::string out;
    while (pos_ < text_.size() && text_[pos_] != '"') {
      char c = text_[pos_++];
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) break;
      c = text_[pos_++];
      switch (c) {
        case 'n':
          out += '\n';
          break;
        case 't':
          out += '\t';
          break;
        case 'r':
          out += '\r';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'u':
          out += utf8(hex4());
          break;
        default:
          out += c;  // \" \\ and \/
      }
    }
    if (pos_ >= text_.size()) fail("unterminated string");
    ++pos_;
    return out;
  }
  unsigned hex4() {
    if (pos_ + 4 > text_.size()) fail("short \\u escape");
    unsigned code = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = text_[pos_++];
      code = code * 16 + static_cast<unsigned>(h <= '9' ? h - '0' : (h | 0x20) - 'a' + 10);
    }
    return code;
  }
  static std::string utf8(unsigned code) {  // the Basic Multilingual Plane
    std::string out;
    if (code < 0x80) {
      out += static_cast<char>(code);
    } else if (code < 0x800) {
      out += static_cast<char>(0xC0 | (code >> 6));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      out += static_cast<char>(0xE0 | (code >> 12));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    }
    return out;
  }
  double number_literal() {
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    if (consume("NaN")) return std::numeric_limits<double>::quiet_NaN();
    if (consume("Infinity")) return kInfinity;
    if (consume("-Infinity")) return -kInfinity;
    double v = 0;
    const char* begin = text_.data() + pos_;
    const auto [end, error] = std::from_chars(begin, text_.data() + text_.size(), v);
    if (error != std::errc() || end == begin) fail("expected a value");
    pos_ += static_cast<std::size_t>(end - begin);
    return v;
  }

  std::string text_;
  std::size_t pos_ = 0;
};

/// tests/fixtures/models.json, parsed at first use.
inline const Json& document() {
  static const Json doc = [] {
    std::ifstream in(CONICA_TEST_FIXTURES);
    if (!in) throw std::runtime_error(std::string("cannot read ") + CONICA_TEST_FIXTURES);
    std::ostringstream text;
    text << in.rdbuf();
    return Parser(text.str()).document();
  }();
  return doc;
}

/// The entry of the registered model `name`; a model without one has no tests.
inline const Json& model(const std::string& name) {
  const Json& models = document()["models"];
  if (!models.has(name)) {
    throw std::runtime_error(std::string(CONICA_TEST_FIXTURES) + " has no entry for the registered model '" + name +
                             "': add its samples, out-of-domain values, solver camera and golden values");
  }
  return models[name];
}

}  // namespace conica_test::fixtures
