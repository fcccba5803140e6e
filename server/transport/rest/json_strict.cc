#include "server/transport/rest/json_strict.h"

#include <cstdint>
#include <string>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "server/transport/rest/error_response.h"

namespace hh::rest {
namespace {

class Checker {
 public:
  Checker(absl::string_view s, int max_depth) : s_(s), max_depth_(max_depth) {}

  absl::Status Run() {
    SkipWs();
    if (!Value(0)) return Error();
    SkipWs();
    if (i_ != s_.size()) {
      Fail("unexpected data after the JSON value");
      return Error();
    }
    return absl::OkStatus();
  }

 private:
  bool Fail(std::string what) {
    if (error_.empty()) error_ = std::move(what);
    return false;
  }
  absl::Status Error() const {
    return BadRequest("INVALID_BODY", absl::StrCat("invalid JSON body: ", error_, " at byte ", i_));
  }
  void SkipWs() {
    while (i_ < s_.size() &&
           (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) {
      ++i_;
    }
  }
  bool Literal(absl::string_view word) {
    if (s_.substr(i_, word.size()) != word) return Fail("invalid literal");
    i_ += word.size();
    return true;
  }
  static int Hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }
  static void AppendUtf8(uint32_t cp, std::string* out) {
    if (cp < 0x80) {
      out->push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
      out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
      out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
      out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }
  // A string at s_[i_] == '"'; its unescaped value goes to *out when out is not null.
  bool String(std::string* out) {
    ++i_;
    while (i_ < s_.size()) {
      const auto c = static_cast<unsigned char>(s_[i_]);
      if (c == '"') {
        ++i_;
        return true;
      }
      if (c < 0x20) return Fail("control character in a string");
      if (c != '\\') {
        if (out != nullptr) out->push_back(static_cast<char>(c));
        ++i_;
        continue;
      }
      if (++i_ >= s_.size()) break;
      const char e = s_[i_++];
      char plain = 0;
      switch (e) {
        case '"':
        case '\\':
        case '/':
          plain = e;
          break;
        case 'b':
          plain = '\b';
          break;
        case 'f':
          plain = '\f';
          break;
        case 'n':
          plain = '\n';
          break;
        case 'r':
          plain = '\r';
          break;
        case 't':
          plain = '\t';
          break;
        case 'u': {
          if (i_ + 4 > s_.size()) return Fail("short \\u escape");
          uint32_t cp = 0;
          for (int k = 0; k < 4; ++k) {
            int h = Hex(s_[i_ + k]);
            if (h < 0) return Fail("invalid \\u escape");
            cp = cp * 16 + static_cast<uint32_t>(h);
          }
          i_ += 4;
          if (out != nullptr) AppendUtf8(cp, out);
          continue;
        }
        default:
          return Fail("invalid escape");
      }
      if (out != nullptr) out->push_back(plain);
    }
    return Fail("unterminated string");
  }
  bool Number() {
    const size_t start = i_;
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    if (i_ >= s_.size()) return Fail("invalid number");
    if (s_[i_] == '0') {
      ++i_;
    } else if (s_[i_] >= '1' && s_[i_] <= '9') {
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    } else {
      return Fail("invalid number");
    }
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      const size_t digits = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
      if (i_ == digits) return Fail("invalid number");
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      const size_t digits = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
      if (i_ == digits) return Fail("invalid number");
    }
    return i_ > start;
  }
  bool Value(int depth) {
    if (i_ >= s_.size()) return Fail("unexpected end of input");
    switch (s_[i_]) {
      case '{':
        return Object(depth + 1);
      case '[':
        return Array(depth + 1);
      case '"':
        return String(nullptr);
      case 't':
        return Literal("true");
      case 'f':
        return Literal("false");
      case 'n':
        return Literal("null");
      default:
        return Number();
    }
  }
  bool Object(int depth) {
    if (depth > max_depth_) return Fail("nesting too deep");
    ++i_;
    SkipWs();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      return true;
    }
    std::unordered_set<std::string> keys;
    for (;;) {
      SkipWs();
      if (i_ < s_.size() && s_[i_] == '}') return Fail("trailing comma in an object");
      if (i_ >= s_.size() || s_[i_] != '"') return Fail("expected a string key");
      std::string key;
      if (!String(&key)) return false;
      if (!keys.insert(key).second) {
        return Fail(absl::StrCat("duplicate key \"", key.substr(0, 64), "\""));
      }
      SkipWs();
      if (i_ >= s_.size() || s_[i_] != ':') return Fail("expected ':'");
      ++i_;
      SkipWs();
      if (!Value(depth)) return false;
      SkipWs();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return true;
      }
      return Fail("expected ',' or '}'");
    }
  }
  bool Array(int depth) {
    if (depth > max_depth_) return Fail("nesting too deep");
    ++i_;
    SkipWs();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      return true;
    }
    for (;;) {
      SkipWs();
      if (i_ < s_.size() && s_[i_] == ']') return Fail("trailing comma in an array");
      if (!Value(depth)) return false;
      SkipWs();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return true;
      }
      return Fail("expected ',' or ']'");
    }
  }

  absl::string_view s_;
  const int max_depth_;
  size_t i_ = 0;
  std::string error_;
};

}  // namespace

absl::Status CheckStrictJson(absl::string_view json, int max_depth) {
  return Checker(json, max_depth).Run();
}

}  // namespace hh::rest
