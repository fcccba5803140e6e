#include "server/ingest/limits.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <limits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "server/ingest/errors.h"

namespace hh::ingest {
namespace {

constexpr int64_t kMax = std::numeric_limits<int64_t>::max();

// a * b, saturating at kMax.
int64_t Mul(int64_t a, uint64_t b) {
  if (a == 0 || b == 0) return 0;
  if (b > static_cast<uint64_t>(kMax) || a > kMax / static_cast<int64_t>(b)) return kMax;
  return a * static_cast<int64_t>(b);
}

int64_t Add(int64_t a, int64_t b) { return a > kMax - b ? kMax : a + b; }

// The first number in `path` (0 when missing or "max").
int64_t ReadLimitFile(const char* path) {
  std::ifstream f(path);
  std::string line;
  if (!f || !std::getline(f, line)) return 0;
  int64_t v = 0;
  if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(line), &v) || v <= 0) return 0;
  return v;
}

}  // namespace

int64_t DecodedBytes(uint64_t nt, uint64_t ny, uint64_t nx) {
  const int64_t slice = Mul(Mul(1, ny), nx);
  const int64_t all = Mul(slice, std::max<uint64_t>(nt, 1));
  return Add(Mul(all, 2 * sizeof(float)), Mul(slice, sizeof(double)));
}

absl::Status CheckDecodedSize(const std::string& path, const std::string& var, uint64_t nt,
                              uint64_t ny, uint64_t nx, int64_t limit_bytes) {
  if (limit_bytes <= 0) return absl::OkStatus();
  const int64_t need = DecodedBytes(nt, ny, nx);
  if (need <= limit_bytes) return absl::OkStatus();
  return IngestError(
      IngestReason::kTooLarge,
      absl::StrFormat("%s: too large: '%s' declares %d time steps x %d x %d nodes, which needs at "
                      "least %d bytes to decode, more than the limit of %d bytes "
                      "(--max-decoded-bytes, default half the memory limit); refused before "
                      "reading",
                      path, var, nt, ny, nx, need, limit_bytes));
}

int64_t MemoryLimitBytes() {
  int64_t limit = 0;
  const auto take = [&limit](int64_t v) {
    if (v > 0) limit = limit == 0 ? v : std::min(limit, v);
  };
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) take(Mul(pages, static_cast<uint64_t>(page)));
  take(ReadLimitFile("/sys/fs/cgroup/memory.max"));
  const int64_t v1 = ReadLimitFile("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  if (v1 < (int64_t{1} << 60)) take(v1);  // v1 reports "no limit" as a huge number
  struct rlimit rl;
  if (::getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
    take(rl.rlim_cur > static_cast<rlim_t>(kMax) ? kMax : static_cast<int64_t>(rl.rlim_cur));
  }
  return limit;
}

int64_t DefaultDecodeBudgetBytes() { return MemoryLimitBytes() / 2; }

absl::Status CheckDeadline(absl::Time deadline, const std::string& path,
                           const std::function<absl::Time()>& now) {
  if ((now ? now() : absl::Now()) <= deadline) return absl::OkStatus();
  return IngestError(IngestReason::kDeadlineExceeded,
                     absl::StrCat(path,
                                  ": ingest deadline exceeded (--ingest-deadline-s); the "
                                  "previous forecasts keep serving"));
}

absl::Status CheckChunkSize(const std::string& path, const std::string& var,
                            const std::vector<size_t>& chunk_lengths, size_t element_bytes,
                            int64_t limit_bytes) {
  if (limit_bytes <= 0) return absl::OkStatus();
  int64_t bytes = static_cast<int64_t>(element_bytes);
  std::string shape;
  for (size_t len : chunk_lengths) {
    bytes = Mul(bytes, len);
    absl::StrAppend(&shape, shape.empty() ? "" : " x ", len);
  }
  if (bytes <= limit_bytes) return absl::OkStatus();
  return IngestError(
      IngestReason::kTooLarge,
      absl::StrFormat(
          "%s: '%s' is stored in chunks of %s values (%d bytes each, decompressed whole "
          "to read any part of one): too large for the decode budget of %d bytes "
          "(--max-decoded-bytes)",
          path, var, shape, bytes, limit_bytes));
}

}  // namespace hh::ingest
