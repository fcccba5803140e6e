// Iridium SBD codecs (server/serving/wire/sbd.h): byte layout, size budgets, quantisation, and
// rejection of corrupted, truncated, oversized and out-of-range messages.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gtest/gtest.h"
#include "server/serving/wire/crc.h"
#include "server/serving/wire/sbd.h"

namespace hh::wire {
namespace {

// Rewrites the CRC trailer after a deliberate edit, so the test reaches the check behind it.
void FixCrc(std::string& bytes) {
  ASSERT_GE(bytes.size(), 2u);
  const uint16_t crc = Crc16CcittFalse(std::string_view(bytes).substr(0, bytes.size() - 2));
  bytes[bytes.size() - 2] = static_cast<char>(crc & 0xFF);
  bytes[bytes.size() - 1] = static_cast<char>(crc >> 8);
}

std::string Bytes(std::initializer_list<int> v) {
  std::string s;
  for (int b : v) s.push_back(static_cast<char>(b));
  return s;
}

double CircularDiffDeg(double a, double b, double period) {
  double d = std::fmod(std::fabs(a - b), period);
  return std::min(d, period - d);
}

HeadingScheduleMsg Schedule(size_t steps) {
  HeadingScheduleMsg m;
  m.sequence = 17;
  m.vessel_handle = 4242;
  m.value_version = 99;
  m.start_unix_s = 1'700'000'000;
  m.step_s = 900;
  m.expiry_unix_s = m.start_unix_s + 12 * 3600;
  m.fallback = Fallback::kDrift;
  m.reachable = true;
  m.stale = false;
  m.ttr_s = 36'000;
  for (size_t i = 0; i < steps; ++i) {
    m.steps.push_back({std::fmod(7.5 * static_cast<double>(i), 360.0), (i % 8) / 7.0});
  }
  return m;
}

PositionReportMsg Report(size_t fixes) {
  PositionReportMsg m;
  m.sequence = 3;
  m.vessel_handle = 4242;
  for (size_t i = 0; i < fixes; ++i) {
    PositionFix f;
    f.time_unix_s = 1'700'000'000 + 1800 * static_cast<int64_t>(i);
    f.lon_deg = -150.0 + 0.01 * static_cast<double>(i);
    f.lat_deg = 20.0 + 0.02 * static_cast<double>(i);
    if (i % 2 == 0) f.sog_mps = 0.37;
    m.fixes.push_back(f);
  }
  return m;
}

TEST(Crc16, StandardCheckValues) {
  EXPECT_EQ(Crc16CcittFalse("123456789"), 0x29B1);  // CRC-16/CCITT-FALSE catalogue check value
  EXPECT_EQ(Crc16CcittFalse(""), 0xFFFF);           // init, no xorout
  EXPECT_EQ(Crc16CcittFalse(std::string(1, '\0')), 0xE1F0);
}

TEST(SbdSizes, BudgetsAndMaxCounts) {
  EXPECT_EQ(HeadingScheduleBytes(48), 128u);
  EXPECT_EQ(kMaxScheduleSteps, 119u);
  EXPECT_EQ(HeadingScheduleBytes(kMaxScheduleSteps), 270u);
  EXPECT_EQ(kMaxPositionFixes, 23u);
  EXPECT_EQ(PositionReportBytes(kMaxPositionFixes), 335u);
  EXPECT_GT(PositionReportBytes(kMaxPositionFixes + 1), kSbdMoMaxBytes);
}

TEST(HeadingSchedule, FortyEightStepsFitOneMtMessage) {
  auto bytes = EncodeHeadingSchedule(Schedule(48));
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_LE(bytes->size(), kSbdMtMaxBytes);
  EXPECT_EQ(bytes->size(), HeadingScheduleBytes(48));
}

TEST(HeadingSchedule, MaxStepsFitAndOneMoreIsRejected) {
  auto bytes = EncodeHeadingSchedule(Schedule(kMaxScheduleSteps));
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_LE(bytes->size(), kSbdMtMaxBytes);
  auto decoded = DecodeHeadingSchedule(*bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(decoded->steps.size(), kMaxScheduleSteps);

  auto too_many = EncodeHeadingSchedule(Schedule(kMaxScheduleSteps + 1));
  EXPECT_EQ(too_many.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeHeadingSchedule(Schedule(0)).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(HeadingSchedule, GoldenByteLayout) {
  HeadingScheduleMsg m;
  m.sequence = 0x04030201;
  m.vessel_handle = 0x0A0B0C0D;
  m.value_version = 7;
  m.start_unix_s = 1'700'000'000;   // 0x6553F100
  m.step_s = 600;                   // 0x0258
  m.expiry_unix_s = 1'700'086'400;  // 0x65554280
  m.fallback = Fallback::kDrift;
  m.reachable = true;
  m.stale = false;
  m.ttr_s = 3600;                                     // 0x0E10
  m.steps = {{90.0, 1.0}, {0.0, 0.0}, {359.9, 0.5}};  // 0xFD00, 0x0000, 32<<10 | 0 = 0x8000
  std::string want = Bytes({0x01, 0x01,               // version, type
                            0x01, 0x02, 0x03, 0x04,   // sequence
                            0x0D, 0x0C, 0x0B, 0x0A,   // vessel_handle
                            0x07, 0x00, 0x00, 0x00,   // value_version
                            0x00, 0xF1, 0x53, 0x65,   // start
                            0x58, 0x02,               // step_s
                            0x80, 0x42, 0x55, 0x65,   // expiry
                            0x05,                     // DRIFT | reachable
                            0x10, 0x0E, 0x00, 0x00,   // ttr_s
                            0x03,                     // N
                            0x00, 0xFD, 0x00, 0x00, 0x00, 0x80,  // steps
                            0x00, 0x00});                        // CRC placeholder
  FixCrc(want);
  auto bytes = EncodeHeadingSchedule(m);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_EQ(*bytes, want);
}

TEST(HeadingSchedule, RandomRoundTripsWithinQuantisation) {
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> heading(0.0, 360.0), unit(0.0, 1.0);
  std::uniform_int_distribution<uint32_t> u32;
  for (int trial = 0; trial < 500; ++trial) {
    HeadingScheduleMsg m;
    m.sequence = u32(rng);
    m.vessel_handle = u32(rng);
    m.value_version = u32(rng);
    m.start_unix_s = u32(rng) / 2;
    m.step_s = 1 + u32(rng) % 65535;
    m.expiry_unix_s = m.start_unix_s + u32(rng) % 1'000'000;
    m.fallback = (trial % 2) ? Fallback::kDrift : Fallback::kHoldHeading;
    m.reachable = (trial % 3) == 0;
    m.stale = (trial % 5) == 0;
    m.risk = static_cast<RiskLevel>(trial % 4);
    if (trial % 4 != 0) m.ttr_s = u32(rng) % 0xFFFFFFFFu;
    const size_t n = 1 + u32(rng) % kMaxScheduleSteps;
    for (size_t i = 0; i < n; ++i) m.steps.push_back({heading(rng), unit(rng)});

    auto bytes = EncodeHeadingSchedule(m);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    ASSERT_EQ(bytes->size(), HeadingScheduleBytes(n));
    auto d = DecodeHeadingSchedule(*bytes);
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_EQ(d->sequence, m.sequence);
    EXPECT_EQ(d->risk, m.risk);
    EXPECT_EQ(d->vessel_handle, m.vessel_handle);
    EXPECT_EQ(d->value_version, m.value_version);
    EXPECT_EQ(d->start_unix_s, m.start_unix_s);
    EXPECT_EQ(d->step_s, m.step_s);
    EXPECT_EQ(d->expiry_unix_s, m.expiry_unix_s);
    EXPECT_EQ(d->fallback, m.fallback);
    EXPECT_EQ(d->reachable, m.reachable);
    EXPECT_EQ(d->stale, m.stale);
    EXPECT_EQ(d->ttr_s, m.ttr_s);
    ASSERT_EQ(d->steps.size(), n);
    for (size_t i = 0; i < n; ++i) {
      EXPECT_GE(d->steps[i].heading_deg, 0.0);
      EXPECT_LT(d->steps[i].heading_deg, 360.0);
      EXPECT_LE(CircularDiffDeg(d->steps[i].heading_deg, m.steps[i].heading_deg, 360.0),
                kHeadingQuantumDeg / 2 + 1e-9);
      EXPECT_LE(std::fabs(d->steps[i].thrust_fraction - m.steps[i].thrust_fraction),
                kThrustQuantum / 2 + 1e-12);
    }
    // Canonical: re-encoding the decoded message reproduces the bytes.
    auto again = EncodeHeadingSchedule(*d);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(*again, *bytes);
  }
}

TEST(HeadingSchedule, EdgeValues) {
  HeadingScheduleMsg m = Schedule(1);
  m.steps = {{359.9, 0.0}, {360.0, 1.0},  {-1.0, 0.5},
             {0.0, 1.0},   {720.25, 0.0}, {kHeadingQuantumDeg * 1023, 1.0}};
  m.ttr_s.reset();
  m.start_unix_s = 0;
  m.expiry_unix_s = kMaxWireUnixS;
  m.step_s = kMaxStepS;
  auto bytes = EncodeHeadingSchedule(m);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  auto d = DecodeHeadingSchedule(*bytes);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->steps[0].heading_deg, 0.0);  // 359.9 wraps to code 0, not 1024
  EXPECT_EQ(d->steps[0].thrust_fraction, 0.0);
  EXPECT_EQ(d->steps[1].heading_deg, 0.0);
  EXPECT_EQ(d->steps[1].thrust_fraction, 1.0);
  EXPECT_NEAR(d->steps[2].heading_deg, 359.0, kHeadingQuantumDeg / 2);  // -1 wraps to 359
  EXPECT_NEAR(d->steps[2].thrust_fraction, 0.5, kThrustQuantum / 2);
  EXPECT_EQ(d->steps[3].heading_deg, 0.0);
  EXPECT_NEAR(d->steps[4].heading_deg, 0.25, kHeadingQuantumDeg / 2);
  EXPECT_EQ(d->steps[5].heading_deg, kHeadingQuantumDeg * 1023);
  EXPECT_FALSE(d->ttr_s.has_value());
  EXPECT_EQ(d->start_unix_s, 0);
  EXPECT_EQ(d->expiry_unix_s, kMaxWireUnixS);
  EXPECT_EQ(d->step_s, kMaxStepS);

  m.ttr_s = 0;
  d = DecodeHeadingSchedule(*EncodeHeadingSchedule(m));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->ttr_s, std::optional<uint32_t>(0));
  m.ttr_s = kTtrUnreachable - 1;
  d = DecodeHeadingSchedule(*EncodeHeadingSchedule(m));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->ttr_s, std::optional<uint32_t>(kTtrUnreachable - 1));
}

TEST(HeadingSchedule, EncodeRejectsBadFields) {
  const double nan = std::nan("");
  const double inf = INFINITY;
  auto rejects = [](const HeadingScheduleMsg& m) {
    return EncodeHeadingSchedule(m).status().code() == absl::StatusCode::kInvalidArgument;
  };
  HeadingScheduleMsg m = Schedule(4);
  ASSERT_TRUE(EncodeHeadingSchedule(m).ok());
  for (double h : {nan, inf, -inf}) {
    m = Schedule(4);
    m.steps[2].heading_deg = h;
    EXPECT_TRUE(rejects(m)) << h;
  }
  for (double t : {nan, inf, -0.001, 1.001}) {
    m = Schedule(4);
    m.steps[3].thrust_fraction = t;
    EXPECT_TRUE(rejects(m)) << t;
  }
  m = Schedule(4);
  m.step_s = 0;
  EXPECT_TRUE(rejects(m));
  m.step_s = kMaxStepS + 1;
  EXPECT_TRUE(rejects(m));
  m = Schedule(4);
  m.start_unix_s = -1;
  EXPECT_TRUE(rejects(m));
  m = Schedule(4);
  m.expiry_unix_s = kMaxWireUnixS + 1;
  EXPECT_TRUE(rejects(m));
  m = Schedule(4);
  m.expiry_unix_s = m.start_unix_s - 1;
  EXPECT_TRUE(rejects(m));
  m = Schedule(4);
  m.ttr_s = kTtrUnreachable;  // the sentinel is not a value
  EXPECT_TRUE(rejects(m));
  m = Schedule(4);
  m.fallback = static_cast<Fallback>(2);
  EXPECT_TRUE(rejects(m));
}

TEST(HeadingSchedule, EverySingleBitFlipIsRejected) {
  auto bytes = EncodeHeadingSchedule(Schedule(48));
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(DecodeHeadingSchedule(*bytes).ok());
  for (size_t i = 0; i < bytes->size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = *bytes;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      EXPECT_FALSE(DecodeHeadingSchedule(bad).ok()) << "byte " << i << " bit " << bit;
    }
  }
}

TEST(HeadingSchedule, EveryTruncationAndTrailingByteIsRejected) {
  auto bytes = EncodeHeadingSchedule(Schedule(10));
  ASSERT_TRUE(bytes.ok());
  for (size_t len = 0; len < bytes->size(); ++len) {
    EXPECT_FALSE(DecodeHeadingSchedule(bytes->substr(0, len)).ok()) << len;
  }
  EXPECT_EQ(DecodeHeadingSchedule(bytes->substr(0, 20)).status().code(),
            absl::StatusCode::kDataLoss);
  std::string longer = *bytes + std::string(1, '\0');
  EXPECT_FALSE(DecodeHeadingSchedule(longer).ok());
  // Even with a CRC that covers the extra byte, the count byte says where the message ends.
  longer = *bytes + std::string(3, '\x5A');
  FixCrc(longer);
  auto status = DecodeHeadingSchedule(longer).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("trailing"), std::string::npos) << status;
}

// A risk level makes the schedule version 2 with the level in bits 4-5 of byte 24, and nothing
// else changes; without one the bytes are exactly version 1's.
TEST(HeadingSchedule, RiskLevelIsVersionTwoWithBitsFourAndFive) {
  const HeadingScheduleMsg plain = Schedule(4);
  const std::string v1 = *EncodeHeadingSchedule(plain);
  EXPECT_EQ(static_cast<uint8_t>(v1[0]), 1);
  EXPECT_EQ(DecodeHeadingSchedule(v1)->risk, RiskLevel::kNotAssessed);
  for (RiskLevel level : {RiskLevel::kLow, RiskLevel::kElevated, RiskLevel::kHigh}) {
    HeadingScheduleMsg m = plain;
    m.risk = level;
    auto bytes = EncodeHeadingSchedule(m);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    ASSERT_EQ(bytes->size(), v1.size());
    EXPECT_EQ(static_cast<uint8_t>((*bytes)[0]), kScheduleRiskVersion);
    EXPECT_EQ(static_cast<uint8_t>((*bytes)[24]),
              static_cast<uint8_t>(v1[24]) | (static_cast<uint8_t>(level) << 4));
    for (size_t i = 1; i + 2 < v1.size(); ++i) {
      if (i != 24) {
        EXPECT_EQ((*bytes)[i], v1[i]) << i;
      }
    }
    auto back = DecodeHeadingSchedule(*bytes);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->risk, level);
    EXPECT_EQ(*EncodeHeadingSchedule(*back), *bytes);  // canonical
  }
  auto edit = [](std::string b, size_t offset, int value) {
    b[offset] = static_cast<char>(value);
    FixCrc(b);
    return DecodeHeadingSchedule(b).status();
  };
  // Version 1 cannot carry a level; version 2 must; bits 6-7 stay reserved; no version 3.
  EXPECT_EQ(edit(v1, 24, static_cast<uint8_t>(v1[24]) | 0x20).code(),
            absl::StatusCode::kInvalidArgument);
  const absl::Status no_level = edit(v1, 0, kScheduleRiskVersion);
  EXPECT_EQ(no_level.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(no_level.message().find("risk level"), std::string::npos) << no_level;
  HeadingScheduleMsg high = plain;
  high.risk = RiskLevel::kHigh;
  const std::string v2 = *EncodeHeadingSchedule(high);
  EXPECT_FALSE(edit(v2, 24, static_cast<uint8_t>(v2[24]) | 0x40).ok());
  EXPECT_NE(edit(v2, 0, 3).message().find("version"), std::string::npos);
  high.risk = static_cast<RiskLevel>(4);
  EXPECT_FALSE(EncodeHeadingSchedule(high).ok());
  // Position reports stay version 1 only.
  std::string report = *EncodePositionReport(Report(1));
  report[0] = static_cast<char>(kScheduleRiskVersion);
  FixCrc(report);
  EXPECT_FALSE(DecodePositionReport(report).ok());
}

TEST(HeadingSchedule, DecodeRejectsBadHeaderFieldsBehindAValidCrc) {
  const std::string good = *EncodeHeadingSchedule(Schedule(5));
  auto with = [&](size_t offset, int value) {
    std::string b = good;
    b[offset] = static_cast<char>(value);
    FixCrc(b);
    return DecodeHeadingSchedule(b).status();
  };
  absl::Status s = with(0, 2);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("version"), std::string::npos) << s;
  EXPECT_NE(with(0, 0).message().find("version"), std::string::npos);
  EXPECT_NE(with(1, kPositionReportType).message().find("type"), std::string::npos);
  EXPECT_FALSE(with(24, 0x02).ok());  // fallback 2
  EXPECT_FALSE(with(24, 0x10).ok());  // reserved bit
  std::string b = good;               // step_s = 0
  b[18] = b[19] = 0;
  FixCrc(b);
  EXPECT_FALSE(DecodeHeadingSchedule(b).ok());
  b = good.substr(0, 30) + std::string(2, '\0');  // N = 0
  b[29] = 0;
  FixCrc(b);
  EXPECT_FALSE(DecodeHeadingSchedule(b).ok());
  b = good;  // expiry before start
  b[23] = 0;
  FixCrc(b);
  EXPECT_FALSE(DecodeHeadingSchedule(b).ok());
  // N = 120 steps with a valid CRC: 272 bytes, one MT message cannot carry it.
  b = good.substr(0, 30);
  b[29] = static_cast<char>(kMaxScheduleSteps + 1);
  b += std::string(2 * (kMaxScheduleSteps + 1) + 2, '\0');
  FixCrc(b);
  EXPECT_EQ(DecodeHeadingSchedule(b).status().code(), absl::StatusCode::kInvalidArgument);
  // A position report is not a heading schedule.
  EXPECT_FALSE(DecodeHeadingSchedule(*EncodePositionReport(Report(2))).ok());
}

TEST(PositionReport, MaxFixesFitAndOneMoreIsRejected) {
  auto bytes = EncodePositionReport(Report(kMaxPositionFixes));
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_LE(bytes->size(), kSbdMoMaxBytes);
  EXPECT_EQ(bytes->size(), 335u);
  auto decoded = DecodePositionReport(*bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(decoded->fixes.size(), kMaxPositionFixes);
  EXPECT_EQ(EncodePositionReport(Report(kMaxPositionFixes + 1)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodePositionReport(Report(0)).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PositionReport, GoldenByteLayout) {
  PositionReportMsg m;
  m.sequence = 5;
  m.vessel_handle = 0x01020304;
  m.fixes = {{1'700'000'000, -122.4194, 45.0, 1.23}, {1, -1e-7, -90.0, std::nullopt}};
  std::string want =
      Bytes({0x01, 0x02, 0x05, 0x00, 0x00, 0x00, 0x04, 0x03, 0x02, 0x01, 0x02,
             // fix 0: time, lon -1224194000 = 0xB7084830, lat 0x1AD27480, sog 123
             0x00, 0xF1, 0x53, 0x65, 0x30, 0x48, 0x08, 0xB7, 0x80, 0x74, 0xD2, 0x1A, 0x7B, 0x00,
             // fix 1: time 1, lon -1, lat -900000000 = 0xCA5B1700, sog absent
             0x01, 0x00, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x17, 0x5B, 0xCA, 0xFF, 0xFF,
             // CRC placeholder
             0x00, 0x00});
  FixCrc(want);
  auto bytes = EncodePositionReport(m);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_EQ(*bytes, want);
}

TEST(PositionReport, RandomRoundTripsWithinQuantisation) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> lon(-180.0, 180.0), lat(-90.0, 90.0), sog(0.0, 5.0);
  std::uniform_int_distribution<uint32_t> u32;
  for (int trial = 0; trial < 500; ++trial) {
    PositionReportMsg m;
    m.sequence = u32(rng);
    m.vessel_handle = u32(rng);
    const size_t k = 1 + u32(rng) % kMaxPositionFixes;
    for (size_t i = 0; i < k; ++i) {
      PositionFix f{u32(rng), lon(rng), lat(rng), std::nullopt};
      if (u32(rng) % 2) f.sog_mps = sog(rng);
      m.fixes.push_back(f);
    }
    auto bytes = EncodePositionReport(m);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    ASSERT_EQ(bytes->size(), PositionReportBytes(k));
    auto d = DecodePositionReport(*bytes);
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_EQ(d->sequence, m.sequence);
    EXPECT_EQ(d->vessel_handle, m.vessel_handle);
    ASSERT_EQ(d->fixes.size(), k);
    for (size_t i = 0; i < k; ++i) {
      const PositionFix& a = m.fixes[i];
      const PositionFix& b = d->fixes[i];
      EXPECT_EQ(b.time_unix_s, a.time_unix_s);
      EXPECT_GE(b.lon_deg, -180.0);
      EXPECT_LT(b.lon_deg, 180.0);
      EXPECT_LE(CircularDiffDeg(a.lon_deg, b.lon_deg, 360.0), kLonLatQuantumDeg / 2 + 1e-12);
      EXPECT_LE(std::fabs(a.lat_deg - b.lat_deg), kLonLatQuantumDeg / 2 + 1e-12);
      ASSERT_EQ(b.sog_mps.has_value(), a.sog_mps.has_value());
      if (a.sog_mps) {
        EXPECT_LE(std::fabs(*a.sog_mps - *b.sog_mps), kSogQuantumMps / 2 + 1e-12);
      }
    }
    auto again = EncodePositionReport(*d);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(*again, *bytes);
  }
}

TEST(PositionReport, EdgeValues) {
  PositionReportMsg m;
  m.sequence = 0xFFFFFFFF;
  m.vessel_handle = 0;
  m.fixes = {{0, -180.0, 90.0, 0.0},
             {kMaxWireUnixS, 180.0, -90.0, kMaxSogMps},
             {5, 179.99999999, 0.0, std::nullopt},  // rounds to 180 -> wraps to -180
             {6, 540.5, 0.0, std::nullopt},
             {7, -180.0000001, 0.0, std::nullopt}};
  auto bytes = EncodePositionReport(m);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  auto d = DecodePositionReport(*bytes);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->sequence, 0xFFFFFFFFu);
  EXPECT_EQ(d->fixes[0].lon_deg, -180.0);
  EXPECT_EQ(d->fixes[0].lat_deg, 90.0);
  EXPECT_EQ(d->fixes[0].sog_mps, std::optional<double>(0.0));
  EXPECT_EQ(d->fixes[1].time_unix_s, kMaxWireUnixS);
  EXPECT_EQ(d->fixes[1].lon_deg, -180.0);  // 180 normalises to -180
  EXPECT_EQ(d->fixes[1].lat_deg, -90.0);
  EXPECT_NEAR(*d->fixes[1].sog_mps, kMaxSogMps, 1e-9);
  EXPECT_EQ(d->fixes[2].lon_deg, -180.0);
  EXPECT_NEAR(d->fixes[3].lon_deg, -179.5, 1e-9);
  EXPECT_NEAR(d->fixes[4].lon_deg, 180.0 - kLonLatQuantumDeg, 1e-9);
  EXPECT_FALSE(d->fixes[2].sog_mps.has_value());
}

TEST(PositionReport, EncodeRejectsBadFields) {
  const double nan = std::nan("");
  const double inf = INFINITY;
  auto rejects = [](const PositionReportMsg& m) {
    return EncodePositionReport(m).status().code() == absl::StatusCode::kInvalidArgument;
  };
  PositionReportMsg m = Report(3);
  ASSERT_TRUE(EncodePositionReport(m).ok());
  for (double v : {nan, inf, -inf}) {
    m = Report(3);
    m.fixes[1].lon_deg = v;
    EXPECT_TRUE(rejects(m)) << v;
  }
  for (double v : {nan, inf, 90.00000001, -90.00000001, 91.0}) {
    m = Report(3);
    m.fixes[1].lat_deg = v;
    EXPECT_TRUE(rejects(m)) << v;
  }
  for (double v : {nan, inf, -0.01, kMaxSogMps + kSogQuantumMps, 1e30}) {
    m = Report(3);
    m.fixes[0].sog_mps = v;
    EXPECT_TRUE(rejects(m)) << v;
  }
  for (int64_t t : {int64_t{-1}, kMaxWireUnixS + 1}) {
    m = Report(3);
    m.fixes[2].time_unix_s = t;
    EXPECT_TRUE(rejects(m)) << t;
  }
}

TEST(PositionReport, EverySingleBitFlipAndTruncationIsRejected) {
  auto bytes = EncodePositionReport(Report(kMaxPositionFixes));
  ASSERT_TRUE(bytes.ok());
  for (size_t i = 0; i < bytes->size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = *bytes;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      EXPECT_FALSE(DecodePositionReport(bad).ok()) << "byte " << i << " bit " << bit;
    }
  }
  for (size_t len = 0; len < bytes->size(); ++len) {
    EXPECT_FALSE(DecodePositionReport(bytes->substr(0, len)).ok()) << len;
  }
  EXPECT_FALSE(DecodePositionReport(*bytes + "x").ok());
}

TEST(PositionReport, DecodeRejectsBadFieldsBehindAValidCrc) {
  const std::string good = *EncodePositionReport(Report(2));
  std::string b = good;
  b[0] = 7;
  FixCrc(b);
  absl::Status s = DecodePositionReport(b).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("version"), std::string::npos) << s;
  // Longitude code 1.8e9 (= +180 deg, not normalised) at offset 11 + 4.
  b = good;
  const uint32_t lon = 1'800'000'000u;
  for (int i = 0; i < 4; ++i) b[15 + i] = static_cast<char>((lon >> (8 * i)) & 0xFF);
  FixCrc(b);
  EXPECT_EQ(DecodePositionReport(b).status().code(), absl::StatusCode::kInvalidArgument);
  // Latitude code 900000001 at offset 11 + 8.
  b = good;
  const uint32_t lat = 900'000'001u;
  for (int i = 0; i < 4; ++i) b[19 + i] = static_cast<char>((lat >> (8 * i)) & 0xFF);
  FixCrc(b);
  EXPECT_EQ(DecodePositionReport(b).status().code(), absl::StatusCode::kInvalidArgument);
  // K = 0.
  b = good.substr(0, 11) + std::string(2, '\0');
  b[10] = 0;
  FixCrc(b);
  EXPECT_FALSE(DecodePositionReport(b).ok());
  // A heading schedule is not a position report.
  EXPECT_FALSE(DecodePositionReport(*EncodeHeadingSchedule(Schedule(3))).ok());
}

TEST(SbdDecoders, ArbitraryBytesNeverCrash) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20000; ++trial) {
    std::string b(rng() % 400, '\0');
    for (char& c : b) c = static_cast<char>(rng());
    if (!b.empty() && trial % 2) b[0] = static_cast<char>(kSbdFormatVersion);
    if (b.size() > 1 && trial % 4 < 2) b[1] = static_cast<char>(1 + trial % 2);
    if (b.size() >= 2 && trial % 8 < 4) FixCrc(b);
    (void)DecodeHeadingSchedule(b);
    (void)DecodePositionReport(b);
  }
}

}  // namespace
}  // namespace hh::wire
