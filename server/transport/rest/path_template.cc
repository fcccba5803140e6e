#include "server/transport/rest/path_template.h"

#include <algorithm>
#include <set>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace hh::rest {
namespace {

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool IsIdentifier(absl::string_view s) {
  if (s.empty() || absl::ascii_isdigit(s[0])) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return absl::ascii_isalnum(c) || c == '_'; });
}

class TemplateParser {
 public:
  explicit TemplateParser(absl::string_view s) : s_(s) {}

  absl::StatusOr<PathTemplate> Parse() {
    PathTemplate t;
    t.source = std::string(s_);
    if (s_.empty() || s_[0] != '/') return Error("must start with '/'");
    pos_ = 1;
    if (absl::Status st = ParseSegments(&t, /*in_variable=*/false); !st.ok()) return st;
    if (pos_ < s_.size() && s_[pos_] == ':') {
      ++pos_;
      t.verb = ParseLiteral();
      if (t.verb.empty()) return Error("empty verb");
    }
    if (pos_ != s_.size()) return Error(absl::StrCat("unexpected '", s_.substr(pos_, 1), "'"));
    int multi = 0;
    for (const PathTemplate::Segment& seg : t.segments) {
      multi += seg.kind == PathTemplate::Kind::kMulti;
    }
    if (multi > 1) return Error("more than one '**'");
    std::set<std::string> names;
    for (const PathTemplate::Variable& v : t.variables) {
      if (!names.insert(absl::StrJoin(v.field_path, ".")).second) {
        return Error("a field is bound twice");
      }
    }
    return t;
  }

 private:
  absl::Status Error(absl::string_view what) const {
    return absl::InvalidArgumentError(
        absl::StrCat("bad path template \"", s_, "\" at offset ", pos_, ": ", what));
  }

  bool AtEnd() const { return pos_ >= s_.size(); }

  std::string ParseLiteral() {
    size_t start = pos_;
    while (!AtEnd() && !absl::StrContains("/:{}*=?# ", s_[pos_])) ++pos_;
    return std::string(s_.substr(start, pos_ - start));
  }

  absl::Status ParseSegments(PathTemplate* t, bool in_variable) {
    while (true) {
      if (absl::Status st = ParseSegment(t, in_variable); !st.ok()) return st;
      if (AtEnd()) return absl::OkStatus();
      char c = s_[pos_];
      if (c == '/') {
        ++pos_;
        continue;
      }
      if (c == ':' || (in_variable && c == '}')) return absl::OkStatus();
      return Error(absl::StrCat("unexpected '", s_.substr(pos_, 1), "'"));
    }
  }

  absl::Status ParseSegment(PathTemplate* t, bool in_variable) {
    if (s_.substr(pos_, 2) == "**") {
      pos_ += 2;
      t->segments.push_back({PathTemplate::Kind::kMulti, ""});
      return absl::OkStatus();
    }
    if (!AtEnd() && s_[pos_] == '*') {
      ++pos_;
      t->segments.push_back({PathTemplate::Kind::kSingle, ""});
      return absl::OkStatus();
    }
    if (!AtEnd() && s_[pos_] == '{') {
      if (in_variable) return Error("nested variable");
      return ParseVariable(t);
    }
    std::string literal = ParseLiteral();
    if (literal.empty()) return Error("empty segment");
    t->segments.push_back({PathTemplate::Kind::kLiteral, std::move(literal)});
    return absl::OkStatus();
  }

  absl::Status ParseVariable(PathTemplate* t) {
    ++pos_;  // '{'
    size_t start = pos_;
    while (!AtEnd() && (absl::ascii_isalnum(s_[pos_]) || s_[pos_] == '_' || s_[pos_] == '.')) {
      ++pos_;
    }
    PathTemplate::Variable v;
    for (absl::string_view part : absl::StrSplit(s_.substr(start, pos_ - start), '.')) {
      if (!IsIdentifier(part)) return Error("bad field path");
      v.field_path.emplace_back(part);
    }
    v.begin = static_cast<int>(t->segments.size());
    if (!AtEnd() && s_[pos_] == '=') {
      ++pos_;
      if (absl::Status st = ParseSegments(t, /*in_variable=*/true); !st.ok()) return st;
    } else {
      t->segments.push_back({PathTemplate::Kind::kSingle, ""});
    }
    if (AtEnd() || s_[pos_] != '}') return Error("expected '}'");
    ++pos_;
    v.end = static_cast<int>(t->segments.size());
    v.multi_segment = v.end - v.begin > 1;
    for (int i = v.begin; i < v.end; ++i) {
      if (t->segments[i].kind == PathTemplate::Kind::kMulti) v.multi_segment = true;
    }
    t->variables.push_back(std::move(v));
    return absl::OkStatus();
  }

  absl::string_view s_;
  size_t pos_ = 0;
};

// Decoding that cannot fail on input SplitRequestPath accepted.
std::string DecodeValidated(absl::string_view s, bool keep_encoded_slash) {
  absl::StatusOr<std::string> d = PercentDecode(s, /*plus_is_space=*/false, keep_encoded_slash);
  return d.ok() ? *std::move(d) : std::string(s);
}

}  // namespace

absl::StatusOr<std::string> PercentDecode(absl::string_view s, bool plus_is_space,
                                          bool keep_encoded_slash) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '%') {
      int hi = i + 2 < s.size() ? HexValue(s[i + 1]) : -1;
      int lo = i + 2 < s.size() ? HexValue(s[i + 2]) : -1;
      if (hi < 0 || lo < 0) {
        return absl::InvalidArgumentError("malformed percent-encoding");
      }
      char decoded = static_cast<char>(hi * 16 + lo);
      if (keep_encoded_slash && decoded == '/') {
        out.append(s.data() + i, 3);
      } else {
        out.push_back(decoded);
      }
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(c);
    }
  }
  return out;
}

absl::StatusOr<std::vector<std::pair<std::string, std::string>>> ParseQueryString(
    absl::string_view query) {
  std::vector<std::pair<std::string, std::string>> out;
  for (absl::string_view part : absl::StrSplit(query, '&', absl::SkipEmpty())) {
    size_t eq = part.find('=');
    absl::string_view name = part.substr(0, eq);
    absl::string_view value = eq == absl::string_view::npos ? "" : part.substr(eq + 1);
    absl::StatusOr<std::string> n = PercentDecode(name, /*plus_is_space=*/true);
    if (!n.ok()) return n.status();
    absl::StatusOr<std::string> v = PercentDecode(value, /*plus_is_space=*/true);
    if (!v.ok()) return v.status();
    out.emplace_back(*std::move(n), *std::move(v));
  }
  return out;
}

absl::StatusOr<PathTemplate> ParsePathTemplate(absl::string_view source) {
  return TemplateParser(source).Parse();
}

absl::StatusOr<SplitPath> SplitRequestPath(absl::string_view path) {
  if (path.empty() || path[0] != '/') {
    return absl::InvalidArgumentError("the request path must start with '/'");
  }
  for (size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '%' &&
        (i + 2 >= path.size() || HexValue(path[i + 1]) < 0 || HexValue(path[i + 2]) < 0)) {
      return absl::InvalidArgumentError("malformed percent-encoding in the request path");
    }
  }
  SplitPath out;
  out.segments = absl::StrSplit(path.substr(1), '/');
  std::string& last = out.segments.back();
  size_t colon = last.rfind(':');
  if (colon != std::string::npos) {
    out.verb = last.substr(colon + 1);
    last.resize(colon);
  }
  return out;
}

std::optional<std::vector<std::pair<std::string, std::string>>> MatchPathTemplate(
    const PathTemplate& tmpl, const SplitPath& path) {
  const int n_t = static_cast<int>(tmpl.segments.size());
  const int n_p = static_cast<int>(path.segments.size());
  int multi = -1;
  for (int i = 0; i < n_t; ++i) {
    if (tmpl.segments[i].kind == PathTemplate::Kind::kMulti) multi = i;
  }
  if (multi < 0 ? n_p != n_t : n_p < n_t - 1) return std::nullopt;
  if (DecodeValidated(path.verb, false) != tmpl.verb) return std::nullopt;
  // start[i]: the first path segment template segment i matches; "**" takes the slack.
  std::vector<int> start(n_t + 1);
  int p = 0;
  for (int i = 0; i < n_t; ++i) {
    start[i] = p;
    p += i == multi ? n_p - (n_t - 1) : 1;
  }
  start[n_t] = p;
  for (int i = 0; i < n_t; ++i) {
    const PathTemplate::Segment& seg = tmpl.segments[i];
    const std::string& raw = path.segments[start[i]];
    if (seg.kind == PathTemplate::Kind::kLiteral) {
      if (DecodeValidated(raw, false) != seg.literal) return std::nullopt;
    } else if (seg.kind == PathTemplate::Kind::kSingle) {
      if (raw.empty()) return std::nullopt;
    }
  }
  std::vector<std::pair<std::string, std::string>> bindings;
  for (const PathTemplate::Variable& v : tmpl.variables) {
    std::string value;
    for (int s = start[v.begin]; s < start[v.end]; ++s) {
      if (s > start[v.begin]) value.push_back('/');
      value += DecodeValidated(path.segments[s], v.multi_segment);
    }
    bindings.emplace_back(absl::StrJoin(v.field_path, "."), std::move(value));
  }
  return bindings;
}

}  // namespace hh::rest
