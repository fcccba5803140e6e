#include "server/serving/wire/sbd.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "server/serving/wire/crc.h"

namespace hh::wire {
namespace {

// ---- little-endian packing -------------------------------------------------------------------

void PutU8(std::string& out, uint8_t v) { out.push_back(static_cast<char>(v)); }
void PutU16(std::string& out, uint16_t v) {
  PutU8(out, static_cast<uint8_t>(v & 0xFF));
  PutU8(out, static_cast<uint8_t>(v >> 8));
}
void PutU32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) PutU8(out, static_cast<uint8_t>((v >> (8 * i)) & 0xFF));
}
void PutI32(std::string& out, int32_t v) { PutU32(out, static_cast<uint32_t>(v)); }

// Bounds-checked little-endian reader over the message body. Callers check the total length up
// front; the reader still refuses to run past the end so that a logic error cannot read out of
// bounds.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  bool U8(uint8_t& v) {
    if (pos_ + 1 > bytes_.size()) return false;
    v = static_cast<uint8_t>(bytes_[pos_++]);
    return true;
  }
  bool U16(uint16_t& v) {
    uint8_t lo, hi;
    if (!U8(lo) || !U8(hi)) return false;
    v = static_cast<uint16_t>(static_cast<uint16_t>(lo) | (static_cast<uint16_t>(hi) << 8));
    return true;
  }
  bool U32(uint32_t& v) {
    uint32_t r = 0;
    for (int i = 0; i < 4; ++i) {
      uint8_t b;
      if (!U8(b)) return false;
      r |= static_cast<uint32_t>(b) << (8 * i);
    }
    v = r;
    return true;
  }
  bool I32(int32_t& v) {
    uint32_t u;
    if (!U32(u)) return false;
    v = static_cast<int32_t>(u);  // modular conversion, well defined since C++20
    return true;
  }

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
};

void AppendCrc(std::string& out) { PutU16(out, Crc16CcittFalse(out)); }

absl::Status Truncated(absl::string_view what) {
  return absl::DataLossError(absl::StrCat(what, ": message truncated"));
}

// Checks version, type, length (from the count byte at count_offset) and CRC. On success sets
// *count to the element count.
absl::Status CheckFrame(std::string_view bytes, absl::string_view what, uint8_t type,
                        uint8_t max_version, size_t header_bytes, size_t count_offset,
                        size_t element_bytes, size_t max_count, size_t max_bytes, size_t* count) {
  if (bytes.empty()) return absl::DataLossError(absl::StrCat(what, ": empty message"));
  const uint8_t version = static_cast<uint8_t>(bytes[0]);
  if (version < kSbdFormatVersion || version > max_version) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, ": unknown format version ", static_cast<int>(version),
        " (supported: ", static_cast<int>(kSbdFormatVersion),
        max_version > kSbdFormatVersion ? absl::StrCat("..", static_cast<int>(max_version)) : "",
        ")"));
  }
  if (bytes.size() < 2) return Truncated(what);
  const uint8_t got_type = static_cast<uint8_t>(bytes[1]);
  if (got_type != type) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": wrong message type ",
                                                   static_cast<int>(got_type), " (expected ",
                                                   static_cast<int>(type), ")"));
  }
  if (bytes.size() <= count_offset) return Truncated(what);
  const size_t n = static_cast<uint8_t>(bytes[count_offset]);
  const size_t expected = header_bytes + element_bytes * n + kCrcBytes;
  if (bytes.size() < expected) {
    return absl::DataLossError(absl::StrCat(what, ": message truncated: ", bytes.size(),
                                            " bytes, the count says ", expected));
  }
  if (bytes.size() > expected) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": ", bytes.size() - expected, " trailing bytes after ", expected));
  }
  const uint16_t want = Crc16CcittFalse(bytes.substr(0, expected - kCrcBytes));
  const uint16_t got = static_cast<uint16_t>(
      static_cast<uint8_t>(bytes[expected - 2]) |
      (static_cast<uint16_t>(static_cast<uint8_t>(bytes[expected - 1])) << 8));
  if (want != got) {
    return absl::DataLossError(absl::StrCat(what, ": CRC mismatch (corrupted message)"));
  }
  if (n == 0) return absl::InvalidArgumentError(absl::StrCat(what, ": zero entries"));
  if (n > max_count || expected > max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": ", n, " entries, at most ", max_count, " fit"));
  }
  *count = n;
  return absl::OkStatus();
}

absl::Status CheckWireTime(int64_t t, absl::string_view field) {
  if (t < kMinWireUnixS || t > kMaxWireUnixS) {
    return absl::InvalidArgumentError(absl::StrCat(field, " = ", t, " is outside [", kMinWireUnixS,
                                                   ", ", kMaxWireUnixS, "] unix seconds"));
  }
  return absl::OkStatus();
}

// Heading -> 10-bit code, wrapping any finite value into [0, 360). (h * 1024) / 360 is exact for
// decoded values q * 360/1024, so re-encoding a decoded heading gives back q.
uint16_t HeadingCode(double heading_deg) {
  double h = std::fmod(heading_deg, 360.0);
  if (h < 0) h += 360.0;
  int64_t q = std::llround(h * (1 << kHeadingBits) / 360.0);
  if (q >= (1 << kHeadingBits)) q -= (1 << kHeadingBits);  // 359.9 -> 0
  if (q < 0) q = 0;                                        // unreachable: h >= 0
  return static_cast<uint16_t>(q);
}

// Longitude -> int32 of 1e-7 deg in [-1.8e9, 1.8e9).
int32_t LonCode(double lon_deg) {
  double lon = lon_deg;
  if (lon < -180.0 || lon >= 180.0) {
    lon = std::fmod(lon + 180.0, 360.0);
    if (lon < 0) lon += 360.0;
    lon -= 180.0;
  }
  int64_t q = std::llround(lon * 1e7);
  if (q >= 1'800'000'000) q -= 3'600'000'000;
  if (q < -1'800'000'000) q = -1'800'000'000;  // rounding noise from the wrap only
  return static_cast<int32_t>(q);
}

}  // namespace

absl::StatusOr<std::string> EncodeHeadingSchedule(const HeadingScheduleMsg& msg) {
  const size_t n = msg.steps.size();
  if (n == 0) return absl::InvalidArgumentError("heading schedule: no steps");
  if (n > kMaxScheduleSteps) {
    return absl::InvalidArgumentError(absl::StrCat("heading schedule: ", n, " steps, at most ",
                                                   kMaxScheduleSteps, " fit in ", kSbdMtMaxBytes,
                                                   " bytes"));
  }
  if (absl::Status s = CheckWireTime(msg.start_unix_s, "heading schedule: start_unix_s"); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckWireTime(msg.expiry_unix_s, "heading schedule: expiry_unix_s");
      !s.ok()) {
    return s;
  }
  if (msg.expiry_unix_s < msg.start_unix_s) {
    return absl::InvalidArgumentError(absl::StrCat("heading schedule: expiry_unix_s ",
                                                   msg.expiry_unix_s, " is before start_unix_s ",
                                                   msg.start_unix_s));
  }
  if (msg.step_s == 0 || msg.step_s > kMaxStepS) {
    return absl::InvalidArgumentError(absl::StrCat("heading schedule: step_s = ", msg.step_s,
                                                   " is outside [1, ", kMaxStepS, "]"));
  }
  if (msg.fallback != Fallback::kHoldHeading && msg.fallback != Fallback::kDrift) {
    return absl::InvalidArgumentError(
        absl::StrCat("heading schedule: unknown fallback ", static_cast<int>(msg.fallback)));
  }
  if (static_cast<uint8_t>(msg.risk) > static_cast<uint8_t>(RiskLevel::kHigh)) {
    return absl::InvalidArgumentError(
        absl::StrCat("heading schedule: unknown risk level ", static_cast<int>(msg.risk)));
  }
  if (msg.ttr_s.has_value() && *msg.ttr_s == kTtrUnreachable) {
    return absl::InvalidArgumentError(absl::StrCat("heading schedule: ttr_s = ", *msg.ttr_s,
                                                   " is the unreachable sentinel; use nullopt"));
  }
  std::string out;
  out.reserve(HeadingScheduleBytes(n));
  // Version 2 only when it says more than version 1 can: a risk level.
  const bool with_risk = msg.risk != RiskLevel::kNotAssessed;
  PutU8(out, with_risk ? kScheduleRiskVersion : kSbdFormatVersion);
  PutU8(out, kHeadingScheduleType);
  PutU32(out, msg.sequence);
  PutU32(out, msg.vessel_handle);
  PutU32(out, msg.value_version);
  PutU32(out, static_cast<uint32_t>(msg.start_unix_s));
  PutU16(out, static_cast<uint16_t>(msg.step_s));
  PutU32(out, static_cast<uint32_t>(msg.expiry_unix_s));
  PutU8(out, static_cast<uint8_t>(static_cast<uint8_t>(msg.fallback) | (msg.reachable ? 4 : 0) |
                                  (msg.stale ? 8 : 0) | (static_cast<uint8_t>(msg.risk) << 4)));
  PutU32(out, msg.ttr_s.value_or(kTtrUnreachable));
  PutU8(out, static_cast<uint8_t>(n));
  for (size_t i = 0; i < n; ++i) {
    const ScheduleStep& step = msg.steps[i];
    if (!std::isfinite(step.heading_deg)) {
      return absl::InvalidArgumentError(
          absl::StrCat("heading schedule: step ", i, ": heading_deg is not finite"));
    }
    if (!(step.thrust_fraction >= 0.0 && step.thrust_fraction <= 1.0)) {  // also rejects NaN
      return absl::InvalidArgumentError(absl::StrCat("heading schedule: step ", i,
                                                     ": thrust_fraction ", step.thrust_fraction,
                                                     " is outside [0, 1]"));
    }
    const uint16_t thrust_q =
        static_cast<uint16_t>(std::llround(step.thrust_fraction * ((1 << kThrustBits) - 1)));
    PutU16(out, static_cast<uint16_t>(HeadingCode(step.heading_deg) | (thrust_q << kHeadingBits)));
  }
  AppendCrc(out);
  return out;
}

absl::StatusOr<HeadingScheduleMsg> DecodeHeadingSchedule(std::string_view bytes) {
  constexpr absl::string_view kWhat = "heading schedule";
  size_t n = 0;
  if (absl::Status s =
          CheckFrame(bytes, kWhat, kHeadingScheduleType, kScheduleRiskVersion, kScheduleHeaderBytes,
                     29, kScheduleStepBytes, kMaxScheduleSteps, kSbdMtMaxBytes, &n);
      !s.ok()) {
    return s;
  }
  Reader r(bytes.substr(2));
  HeadingScheduleMsg msg;
  uint32_t start = 0, expiry = 0, ttr = 0;
  uint16_t step_s = 0;
  uint8_t bits = 0, count = 0;
  if (!r.U32(msg.sequence) || !r.U32(msg.vessel_handle) || !r.U32(msg.value_version) ||
      !r.U32(start) || !r.U16(step_s) || !r.U32(expiry) || !r.U8(bits) || !r.U32(ttr) ||
      !r.U8(count)) {
    return Truncated(kWhat);
  }
  if (step_s == 0) return absl::InvalidArgumentError("heading schedule: step_s is 0");
  if (expiry < start) {
    return absl::InvalidArgumentError(
        absl::StrCat("heading schedule: expiry ", expiry, " is before start ", start));
  }
  // Version 1 has no risk bits; version 2 always has a risk level (canonical: a message without
  // one is version 1).
  const bool v2 = static_cast<uint8_t>(bytes[0]) == kScheduleRiskVersion;
  if ((bits & (v2 ? 0xC0 : 0xF0)) != 0) {
    return absl::InvalidArgumentError(absl::StrCat("heading schedule: reserved flag bits set (0x",
                                                   absl::Hex(static_cast<unsigned>(bits)), ")"));
  }
  if (v2 && (bits & 0x30) == 0) {
    return absl::InvalidArgumentError(
        "heading schedule: version 2 without a risk level (such a schedule is version 1)");
  }
  msg.risk = static_cast<RiskLevel>((bits >> 4) & 0x03);
  const uint8_t fallback = bits & 0x03;
  if (fallback > static_cast<uint8_t>(Fallback::kDrift)) {
    return absl::InvalidArgumentError(
        absl::StrCat("heading schedule: unknown fallback ", static_cast<int>(fallback)));
  }
  msg.start_unix_s = start;
  msg.step_s = step_s;
  msg.expiry_unix_s = expiry;
  msg.fallback = static_cast<Fallback>(fallback);
  msg.reachable = (bits & 0x04) != 0;
  msg.stale = (bits & 0x08) != 0;
  if (ttr != kTtrUnreachable) msg.ttr_s = ttr;
  msg.steps.resize(n);
  for (size_t i = 0; i < n; ++i) {
    uint16_t code = 0;
    if (!r.U16(code)) return Truncated(kWhat);
    const unsigned heading_q = code & ((1u << kHeadingBits) - 1);
    const unsigned thrust_q = code >> kHeadingBits;
    msg.steps[i].heading_deg = heading_q * kHeadingQuantumDeg;
    msg.steps[i].thrust_fraction = thrust_q / static_cast<double>((1 << kThrustBits) - 1);
  }
  return msg;
}

absl::StatusOr<std::string> EncodePositionReport(const PositionReportMsg& msg) {
  const size_t k = msg.fixes.size();
  if (k == 0) return absl::InvalidArgumentError("position report: no fixes");
  if (k > kMaxPositionFixes) {
    return absl::InvalidArgumentError(absl::StrCat("position report: ", k, " fixes, at most ",
                                                   kMaxPositionFixes, " fit in ", kSbdMoMaxBytes,
                                                   " bytes"));
  }
  std::string out;
  out.reserve(PositionReportBytes(k));
  PutU8(out, kSbdFormatVersion);
  PutU8(out, kPositionReportType);
  PutU32(out, msg.sequence);
  PutU32(out, msg.vessel_handle);
  PutU8(out, static_cast<uint8_t>(k));
  for (size_t i = 0; i < k; ++i) {
    const PositionFix& fix = msg.fixes[i];
    const std::string where = absl::StrCat("position report: fix ", i, ": ");
    if (absl::Status s = CheckWireTime(fix.time_unix_s, where + "time_unix_s"); !s.ok()) return s;
    if (!std::isfinite(fix.lon_deg)) {
      return absl::InvalidArgumentError(where + "lon_deg is not finite");
    }
    if (!(fix.lat_deg >= -90.0 && fix.lat_deg <= 90.0)) {  // also rejects NaN
      return absl::InvalidArgumentError(
          absl::StrCat(where, "lat_deg ", fix.lat_deg, " is outside [-90, 90]"));
    }
    uint16_t sog_q = kSogAbsent;
    if (fix.sog_mps.has_value()) {
      const double sog = *fix.sog_mps;
      const int64_t q =
          std::isfinite(sog) && sog >= 0 && sog <= 2 * kMaxSogMps ? std::llround(sog * 100.0) : -1;
      if (q < 0 || q >= kSogAbsent) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "sog_mps ", sog, " is outside [0, ", kMaxSogMps, "]"));
      }
      sog_q = static_cast<uint16_t>(q);
    }
    PutU32(out, static_cast<uint32_t>(fix.time_unix_s));
    PutI32(out, LonCode(fix.lon_deg));
    PutI32(out, static_cast<int32_t>(std::llround(fix.lat_deg * 1e7)));
    PutU16(out, sog_q);
  }
  AppendCrc(out);
  return out;
}

absl::StatusOr<PositionReportMsg> DecodePositionReport(std::string_view bytes) {
  constexpr absl::string_view kWhat = "position report";
  size_t k = 0;
  if (absl::Status s =
          CheckFrame(bytes, kWhat, kPositionReportType, kSbdFormatVersion, kReportHeaderBytes, 10,
                     kFixBytes, kMaxPositionFixes, kSbdMoMaxBytes, &k);
      !s.ok()) {
    return s;
  }
  Reader r(bytes.substr(2));
  PositionReportMsg msg;
  uint8_t count = 0;
  if (!r.U32(msg.sequence) || !r.U32(msg.vessel_handle) || !r.U8(count)) return Truncated(kWhat);
  msg.fixes.resize(k);
  for (size_t i = 0; i < k; ++i) {
    uint32_t t = 0;
    int32_t lon_q = 0, lat_q = 0;
    uint16_t sog_q = 0;
    if (!r.U32(t) || !r.I32(lon_q) || !r.I32(lat_q) || !r.U16(sog_q)) return Truncated(kWhat);
    if (lon_q < -1'800'000'000 || lon_q >= 1'800'000'000) {
      return absl::InvalidArgumentError(absl::StrCat(
          "position report: fix ", i, ": longitude code ", lon_q, " is outside [-180, 180) deg"));
    }
    if (lat_q < -900'000'000 || lat_q > 900'000'000) {
      return absl::InvalidArgumentError(absl::StrCat("position report: fix ", i, ": latitude code ",
                                                     lat_q, " is outside [-90, 90] deg"));
    }
    PositionFix& fix = msg.fixes[i];
    fix.time_unix_s = t;
    fix.lon_deg = lon_q / 1e7;
    fix.lat_deg = lat_q / 1e7;
    if (sog_q != kSogAbsent) fix.sog_mps = sog_q / 100.0;
  }
  return msg;
}

}  // namespace hh::wire
