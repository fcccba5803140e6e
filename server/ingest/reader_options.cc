#include "server/ingest/reader_options.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/planning/common/time_util.h"

namespace hh::ingest {

const std::vector<ReaderOptionSpec>& ReaderOptionSpecs() {
  static const std::vector<ReaderOptionSpec> kSpecs = {
      {"source", true, false, true, "reader: hycom|cmems|cf (default: detect)"},
      {"issued", true, false, true, "issue time, RFC 3339, if the files lack one"},
      {"u-var", true, false, false, "name of the eastward current variable"},
      {"v-var", true, false, false, "name of the northward current variable"},
      {"vector-frame", true, false, false,
       "u/v frame: auto (from standard_name), east-north, or grid (rotated)"},
      {"zero-is-water", false, false, false,
       "u = v = 0 at every time is calm water (default: land, as NEMO writes it)"},
      {"time-units", true, false, false,
       "time units to use instead of the file's, e.g. 'hours since 2024-01-01'"},
      {"time-origin", true, false, false,
       "RFC 3339 date replacing the one in the file's time units"},
      {"valid-time", true, false, false,
       "RFC 3339 time of a file without a time axis (a mean: held steady)"},
      {"v-file", true, true, false,
       "NEMO C-grid: the file holding v (grid_V) beside the U file given"},
      {"mesh", true, true, false,
       "NEMO C-grid: mesh_mask or coordinates file (glamt/gphit, tmask, ...)"},
      {"mask", true, true, false,
       "land/sea mask FILE[:VAR] (1 = water), or VAR in the forecast file"},
      {"roms-barotropic", false, false, false,
       "ROMS/CROCO: read the depth means ubar/vbar instead of the surface u/v"},
      {"grid-deg", true, false, true,
       "regrid spacing (degrees) for curvilinear, projected and POP grids (default: the native "
       "spacing); regular lon/lat files keep their grid"},
  };
  return kSpecs;
}

namespace {

const ReaderOptionSpec* FindSpec(const std::string& name) {
  for (const ReaderOptionSpec& s : ReaderOptionSpecs()) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

absl::StatusOr<double> Time(const std::string& value) {
  absl::StatusOr<double> t = ParseRfc3339(value);
  if (!t.ok()) return absl::InvalidArgumentError(t.status().message());
  return t;
}

absl::Status ApplyOne(const ReaderOptionSpec& spec, const std::string& value,
                      const ReaderOptionContext& context, bool* barotropic, ReadOptions* o) {
  const std::string name = spec.name;
  if (!spec.takes_value) {
    if (value != "true" && value != "false") {
      return absl::InvalidArgumentError(
          absl::StrCat("is a flag: give true or false, got '", value, "'"));
    }
    const bool on = value == "true";
    if (name == "zero-is-water") o->zero_is_water = on;
    if (name == "roms-barotropic") *barotropic = on;
    return absl::OkStatus();
  }
  if (value.empty()) return absl::InvalidArgumentError("needs a value");
  if (name == "source") {
    if (value != "auto" && value != "hycom" && value != "cmems" && value != "cf") {
      return absl::InvalidArgumentError(
          absl::StrCat("must be hycom, cmems or cf (or auto), got '", value, "'"));
    }
    o->source = value;
  } else if (name == "issued") {
    absl::StatusOr<double> t = Time(value);
    if (!t.ok()) return t.status();
    o->issued_unix_s = *t;
  } else if (name == "u-var") {
    o->u_var = value;
  } else if (name == "v-var") {
    o->v_var = value;
  } else if (name == "vector-frame") {
    if (value != "auto" && value != "east-north" && value != "grid") {
      return absl::InvalidArgumentError(
          absl::StrCat("must be auto, east-north or grid, got '", value, "'"));
    }
    o->vector_frame = value;
  } else if (name == "time-units") {
    if (absl::Status s = ParseCfTimeUnits(value).status(); !s.ok()) {
      return absl::InvalidArgumentError(s.message());
    }
    o->time_units = value;
  } else if (name == "time-origin") {
    absl::StatusOr<double> t = Time(value);
    if (!t.ok()) return t.status();
    o->time_origin_unix_s = *t;
  } else if (name == "valid-time") {
    absl::StatusOr<double> t = Time(value);
    if (!t.ok()) return t.status();
    o->valid_time_unix_s = *t;
  } else if (name == "grid-deg") {
    char* end = nullptr;
    const double d = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0' || !(d >= 0 && d <= 10)) {
      return absl::InvalidArgumentError(
          absl::StrCat("must be a number in [0, 10] (0: native spacing), got '", value, "'"));
    }
    o->regrid_deg = d;
  } else if (name == "v-file" || name == "mesh") {
    absl::StatusOr<std::string> path = context.resolve(value);
    if (!path.ok()) return absl::InvalidArgumentError(path.status().message());
    (name == "v-file" ? o->v_file : o->mesh_file) = *path;
  } else if (name == "mask") {
    // FILE:VAR, FILE, or VAR of the forecast file (no colon, no file of that name, no '/' and no
    // ".nc": a missing FILE is then reported as missing).
    const size_t colon = value.rfind(':');
    std::string file = colon == std::string::npos ? value : value.substr(0, colon);
    std::string var = colon == std::string::npos ? "" : value.substr(colon + 1);
    if (colon != std::string::npos && var.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("'", value, "': no variable after ':'"));
    }
    const bool looks_like_file = file.find('/') != std::string::npos || file.ends_with(".nc");
    if (colon == std::string::npos && !looks_like_file) {
      const bool exists = context.exists ? context.exists(file) : std::filesystem::exists(file);
      if (!exists) {
        o->mask_file.clear();
        o->mask_var = file;
        return absl::OkStatus();
      }
    }
    if (file.empty()) return absl::InvalidArgumentError(absl::StrCat("'", value, "': no file"));
    absl::StatusOr<std::string> path = context.resolve(file);
    if (!path.ok()) return absl::InvalidArgumentError(path.status().message());
    o->mask_file = *path;
    o->mask_var = var;
  }
  return absl::OkStatus();
}

std::string KnownNames() {
  std::vector<std::string> names;
  for (const ReaderOptionSpec& s : ReaderOptionSpecs()) names.push_back(s.name);
  return absl::StrJoin(names, ", ");
}

}  // namespace

absl::Status ApplyReaderOptions(const ReaderOptionValues& values,
                                const ReaderOptionContext& context, ReadOptions* out) {
  std::set<std::string> seen;
  bool barotropic = false;
  for (const auto& [name, value] : values) {
    const ReaderOptionSpec* spec = FindSpec(name);
    if (spec == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(
          context.prefix, name, ": unknown reader option (known: ", KnownNames(), ")"));
    }
    if (!seen.insert(name).second) {
      return absl::InvalidArgumentError(absl::StrCat(context.prefix, name, ": given twice"));
    }
    if (absl::Status s = ApplyOne(*spec, value, context, &barotropic, out); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(context.prefix, name, ": ", s.message()));
    }
  }
  if (barotropic) {
    if (seen.contains("u-var") || seen.contains("v-var")) {
      return absl::InvalidArgumentError(
          absl::StrCat(context.prefix, "roms-barotropic: names ubar/vbar itself: leave out ",
                       context.prefix, "u-var/", context.prefix, "v-var"));
    }
    out->u_var = "ubar";
    out->v_var = "vbar";
  }
  return absl::OkStatus();
}

std::string ReadOptionsFingerprint(const ReadOptions& o) {
  std::vector<std::string> parts;
  const auto add = [&parts](const char* k, const std::string& v) {
    parts.push_back(absl::StrCat(k, "=", v));
  };
  if (o.source != "auto" && !o.source.empty()) add("source", o.source);
  if (!o.u_var.empty()) add("u-var", o.u_var);
  if (!o.v_var.empty()) add("v-var", o.v_var);
  if (o.issued_unix_s) add("issued", absl::StrFormat("%.3f", *o.issued_unix_s));
  if (o.regrid_deg > 0) add("grid-deg", absl::StrFormat("%.17g", o.regrid_deg));
  if (o.zero_is_water) add("zero-is-water", "true");
  if (o.vector_frame != "auto" && !o.vector_frame.empty()) add("vector-frame", o.vector_frame);
  if (!o.time_units.empty()) add("time-units", o.time_units);
  if (o.time_origin_unix_s) add("time-origin", absl::StrFormat("%.3f", *o.time_origin_unix_s));
  if (o.valid_time_unix_s) add("valid-time", absl::StrFormat("%.3f", *o.valid_time_unix_s));
  // The files' contents are hashed in their own right; here only their roles.
  if (!o.v_file.empty()) add("v-file", "FILE");
  if (!o.mesh_file.empty()) add("mesh", "FILE");
  if (!o.mask_file.empty() || !o.mask_var.empty()) {
    add("mask", absl::StrCat(o.mask_file.empty() ? "" : "FILE:", o.mask_var));
  }
  return absl::StrJoin(parts, "\n");
}

namespace {

// A flat JSON object parser: strings (with the usual escapes; \u for ASCII only), true, false,
// numbers.
class FlatJson {
 public:
  explicit FlatJson(const std::string& s) : s_(s) {}

  absl::StatusOr<ReaderOptionValues> Parse() {
    ReaderOptionValues out;
    Skip();
    if (!Eat('{')) return Error("expected a JSON object {\"option\": value, ...}");
    Skip();
    if (Eat('}')) return End(out);
    while (true) {
      Skip();
      absl::StatusOr<std::string> key = String();
      if (!key.ok()) return key.status();
      Skip();
      if (!Eat(':')) return Error("expected ':'");
      Skip();
      absl::StatusOr<std::string> value = Value(*key);
      if (!value.ok()) return value.status();
      out.emplace_back(*key, *value);
      Skip();
      if (Eat('}')) return End(out);
      if (!Eat(',')) return Error("expected ',' or '}'");
    }
  }

 private:
  absl::StatusOr<ReaderOptionValues> End(ReaderOptionValues& out) {
    Skip();
    if (pos_ != s_.size()) return Error("text after the object");
    return std::move(out);
  }
  absl::Status Error(const std::string& what) const {
    return absl::InvalidArgumentError(absl::StrCat("options JSON: ", what, " at byte ", pos_));
  }
  void Skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool Eat(char c) {
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool EatWord(const char* w) {
    const std::string word(w);
    if (s_.compare(pos_, word.size(), word) != 0) return false;
    pos_ += word.size();
    return true;
  }
  absl::StatusOr<std::string> String() {
    if (!Eat('"')) return Error("expected a string");
    std::string out;
    while (pos_ < s_.size() && s_[pos_] != '"') {
      char c = s_[pos_++];
      if (static_cast<unsigned char>(c) < 0x20) return Error("control character in a string");
      if (c == '\\') {
        if (pos_ >= s_.size()) break;
        const char e = s_[pos_++];
        switch (e) {
          case '"':
          case '\\':
          case '/':
            c = e;
            break;
          case 'n':
            c = '\n';
            break;
          case 't':
            c = '\t';
            break;
          case 'u': {
            if (pos_ + 4 > s_.size()) return Error("short \\u escape");
            const long code = std::strtol(s_.substr(pos_, 4).c_str(), nullptr, 16);
            if (code <= 0 || code > 0x7e) return Error("\\u escape outside ASCII");
            c = static_cast<char>(code);
            pos_ += 4;
            break;
          }
          default:
            return Error("unknown escape");
        }
      }
      out += c;
    }
    if (!Eat('"')) return Error("unterminated string");
    return out;
  }
  absl::StatusOr<std::string> Value(const std::string& key) {
    if (pos_ < s_.size() && s_[pos_] == '"') return String();
    if (EatWord("true")) return std::string("true");
    if (EatWord("false")) return std::string("false");
    const size_t start = pos_;
    while (pos_ < s_.size() &&
           (std::isdigit(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '-' ||
            s_[pos_] == '+' || s_[pos_] == '.' || s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
    }
    if (pos_ > start) return s_.substr(start, pos_ - start);
    return Error(
        absl::StrCat("the value of '", key, "' must be a string, true, false or a number"));
  }

  const std::string& s_;
  size_t pos_ = 0;
};

}  // namespace

absl::StatusOr<ReaderOptionValues> ParseOptionsJson(const std::string& json) {
  return FlatJson(json).Parse();
}

}  // namespace hh::ingest
