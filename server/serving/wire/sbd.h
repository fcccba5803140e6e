// Iridium SBD binary codecs: the heading schedule the server sends to a vessel (mobile-terminated,
// one MT message, <= 270 bytes) and the position report a vessel sends to the server
// (mobile-originated, one MO message, <= 340 bytes). Pure C++: no protobuf, no I/O, no globals.
//
// All multi-byte integers are little-endian, packed byte by byte (never memcpy of structs). Both
// messages end with a CRC-16/CCITT-FALSE (crc.h) over every preceding byte, stored little-endian.
//
// Heading schedule (type 0x01), 32 + 2 N bytes, 1 <= N <= kMaxScheduleSteps (119). Version 1,
// or version 2 when it carries a stranding-risk level (the same layout; a version-1 decoder
// rejects version 2, so the server sends version 2 only when a level was assessed):
//   off  size  field
//    0    1    format version (= 1)
//    1    1    message type (= 0x01)
//    2    4    sequence (uint32)
//    6    4    vessel_handle (uint32)
//   10    4    value_version (uint32)
//   14    4    start_unix_s (uint32, UTC unix seconds, 1970..2106)
//   18    2    step_s (uint16, > 0)
//   20    4    expiry_unix_s (uint32, UTC unix seconds, >= start_unix_s)
//   24    1    bits 0-1 fallback (0 HOLD_HEADING, 1 DRIFT), bit 2 reachable, bit 3 stale,
//              bits 4-5 risk level (version 2 only, 1..3; 0 in version 1), bits 6-7 reserved
//              (must be 0)
//   25    4    ttr_s at start (uint32 seconds; 0xFFFFFFFF = unreachable / absent)
//   29    1    N, number of steps
//   30   2N    steps, one uint16 each: bits 0-9 heading (q * 360/1024 deg), bits 10-15 thrust
//              (q / 63)
//   30+2N 2    CRC-16/CCITT-FALSE of bytes [0, 30+2N)
// Step i covers [start + i*step_s, start + (i+1)*step_s).
//
// Position report (version 1, type 0x02), 13 + 14 K bytes, 1 <= K <= kMaxPositionFixes (23):
//   off  size  field
//    0    1    format version (= 1)
//    1    1    message type (= 0x02)
//    2    4    sequence (uint32; the server dedupes retries on (vessel_handle, sequence))
//    6    4    vessel_handle (uint32)
//   10    1    K, number of fixes
//   11   14K   fixes, each: time_unix_s (uint32), lon (int32, 1e-7 deg, in [-180, 180)),
//              lat (int32, 1e-7 deg, in [-90, 90]), sog (uint16, 0.01 m/s; 0xFFFF = absent)
//   11+14K 2   CRC-16/CCITT-FALSE of bytes [0, 11+14K)
//
// Quantisation (round to nearest; max error is half a quantum):
//   heading  kHeadingQuantumDeg = 360/1024 deg (0.352 deg; error <= 0.176 deg, circular). Any
//            finite heading is wrapped into [0, 360); 359.9 encodes as 0.
//   thrust   kThrustQuantum = 1/63 (error <= 1/126); 0 and 1 are exact. Must be in [0, 1].
//   lon/lat  kLonLatQuantumDeg = 1e-7 deg (<= 1.11 cm on the meridian; error <= 0.56 cm). Any
//            finite longitude is wrapped into [-180, 180) (180 encodes as -180).
//   sog      kSogQuantumMps = 0.01 m/s, in [0, 655.34] m/s.
//
// Guarantees: Encode* returns InvalidArgument (never a truncated message) for NaN/inf, values out
// of range, times outside [0, 2^32 - 1] unix seconds, empty or too long step/fix lists. Decode*
// never crashes or invokes UB on any input; it returns DataLoss for truncated input or a CRC
// mismatch and InvalidArgument for an unknown version, a wrong message type, trailing bytes,
// reserved bits set or field values out of range. The encoding is canonical: for every accepted
// byte string b, Encode(Decode(b)) == b, and Decode(Encode(m)) is m within the quantisation.
#ifndef HITCHHIKE_SERVER_SERVING_WIRE_SBD_H_
#define HITCHHIKE_SERVER_SERVING_WIRE_SBD_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace hh::wire {

inline constexpr size_t kSbdMtMaxBytes = 270;  // Iridium SBD mobile-terminated payload limit
inline constexpr size_t kSbdMoMaxBytes = 340;  // Iridium SBD mobile-originated payload limit

inline constexpr uint8_t kSbdFormatVersion = 1;
inline constexpr uint8_t kScheduleRiskVersion = 2;  // heading schedules with a risk level
inline constexpr uint8_t kHeadingScheduleType = 0x01;
inline constexpr uint8_t kPositionReportType = 0x02;

// Heading schedule sizes and quantisation.
inline constexpr size_t kScheduleHeaderBytes = 30;
inline constexpr size_t kScheduleStepBytes = 2;
inline constexpr size_t kCrcBytes = 2;
constexpr size_t HeadingScheduleBytes(size_t steps) {
  return kScheduleHeaderBytes + kScheduleStepBytes * steps + kCrcBytes;
}
inline constexpr size_t kMaxScheduleSteps =
    (kSbdMtMaxBytes - kScheduleHeaderBytes - kCrcBytes) / kScheduleStepBytes;  // 119
inline constexpr int kHeadingBits = 10;
inline constexpr int kThrustBits = 6;
inline constexpr double kHeadingQuantumDeg = 360.0 / (1 << kHeadingBits);  // 0.3515625
inline constexpr double kThrustQuantum = 1.0 / ((1 << kThrustBits) - 1);   // 1/63
inline constexpr uint32_t kTtrUnreachable = 0xFFFFFFFF;  // wire sentinel for ttr_s absent
inline constexpr uint32_t kMaxStepS = 0xFFFF;

// Position report sizes and quantisation.
inline constexpr size_t kReportHeaderBytes = 11;
inline constexpr size_t kFixBytes = 14;
constexpr size_t PositionReportBytes(size_t fixes) {
  return kReportHeaderBytes + kFixBytes * fixes + kCrcBytes;
}
inline constexpr size_t kMaxPositionFixes =
    (kSbdMoMaxBytes - kReportHeaderBytes - kCrcBytes) / kFixBytes;  // 23
inline constexpr double kLonLatQuantumDeg = 1e-7;
inline constexpr double kLonLatQuantumM = 0.0111;  // 1e-7 deg of a 6371 km great circle
inline constexpr double kSogQuantumMps = 0.01;
inline constexpr uint16_t kSogAbsent = 0xFFFF;                           // wire sentinel
inline constexpr double kMaxSogMps = (kSogAbsent - 1) * kSogQuantumMps;  // 655.34

// Times on the wire are uint32 unix seconds.
inline constexpr int64_t kMinWireUnixS = 0;
inline constexpr int64_t kMaxWireUnixS = 0xFFFFFFFF;  // 2106-02-07T06:28:15Z

static_assert(HeadingScheduleBytes(kMaxScheduleSteps) <= kSbdMtMaxBytes);
static_assert(HeadingScheduleBytes(kMaxScheduleSteps + 1) > kSbdMtMaxBytes);
static_assert(HeadingScheduleBytes(48) <= kSbdMtMaxBytes);
static_assert(PositionReportBytes(kMaxPositionFixes) <= kSbdMoMaxBytes);
static_assert(PositionReportBytes(kMaxPositionFixes + 1) > kSbdMoMaxBytes);
static_assert(kMaxScheduleSteps <= 255 && kMaxPositionFixes <= 255);  // count is one byte

struct ScheduleStep {
  double heading_deg = 0;      // compass heading, degrees clockwise from north, [0, 360)
  double thrust_fraction = 0;  // [0, 1] of the vessel's maximum thrust
  friend bool operator==(const ScheduleStep&, const ScheduleStep&) = default;
};

enum class Fallback : uint8_t { kHoldHeading = 0, kDrift = 1 };

// The vessel's stranding risk over the next hours (docs/sbd.md gives the thresholds).
enum class RiskLevel : uint8_t { kNotAssessed = 0, kLow = 1, kElevated = 2, kHigh = 3 };

struct HeadingScheduleMsg {
  uint32_t sequence = 0;
  uint32_t vessel_handle = 0;
  uint32_t value_version = 0;
  int64_t start_unix_s = 0;   // UTC, time of steps[0]
  uint32_t step_s = 0;        // > 0, <= kMaxStepS
  int64_t expiry_unix_s = 0;  // UTC; after it the vessel stops trusting the schedule
  Fallback fallback = Fallback::kHoldHeading;
  bool reachable = false;
  bool stale = false;
  RiskLevel risk = RiskLevel::kNotAssessed;  // kNotAssessed encodes as version 1
  std::optional<uint32_t> ttr_s;             // time-to-reach from the start; nullopt = unreachable
  std::vector<ScheduleStep> steps;
  friend bool operator==(const HeadingScheduleMsg&, const HeadingScheduleMsg&) = default;
};

struct PositionFix {
  int64_t time_unix_s = 0;        // UTC
  double lon_deg = 0;             // [-180, 180) after decoding
  double lat_deg = 0;             // [-90, 90]
  std::optional<double> sog_mps;  // speed over ground, nullopt = not measured
  friend bool operator==(const PositionFix&, const PositionFix&) = default;
};

struct PositionReportMsg {
  uint32_t sequence = 0;
  uint32_t vessel_handle = 0;
  std::vector<PositionFix> fixes;  // 1..kMaxPositionFixes, any order
  friend bool operator==(const PositionReportMsg&, const PositionReportMsg&) = default;
};

absl::StatusOr<std::string> EncodeHeadingSchedule(const HeadingScheduleMsg& msg);
absl::StatusOr<HeadingScheduleMsg> DecodeHeadingSchedule(std::string_view bytes);

absl::StatusOr<std::string> EncodePositionReport(const PositionReportMsg& msg);
absl::StatusOr<PositionReportMsg> DecodePositionReport(std::string_view bytes);

}  // namespace hh::wire

#endif  // HITCHHIKE_SERVER_SERVING_WIRE_SBD_H_
