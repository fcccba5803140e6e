#include "storage/blob.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "storage/hash.h"

namespace hh::storage {
namespace {

constexpr char kMagic[8] = {'H', 'H', 'B', 'L', 'O', 'B', '\0', '\0'};
constexpr size_t kHeaderChecksumSpan = offsetof(BlobHeader, header_checksum);
static_assert(kHeaderChecksumSpan == 120);

size_t AlignUp(size_t x) { return (x + kBlobAlignment - 1) / kBlobAlignment * kBlobAlignment; }

absl::Status WriteError(int err, const std::string& path) {
  const std::string msg = absl::StrCat("cannot write blob ", path, ": ", std::strerror(err));
  if (err == ENOSPC || err == EDQUOT) return absl::ResourceExhaustedError(msg);
  return absl::InternalError(msg);
}

absl::Status Corrupt(const std::string& path, const std::string& why) {
  return absl::DataLossError(absl::StrCat("blob ", path, " is corrupted: ", why));
}

void PutString(std::vector<uint8_t>& out, const std::string& s) {
  const uint32_t n = static_cast<uint32_t>(s.size());
  const size_t at = out.size();
  out.resize(at + 4 + n);
  std::memcpy(out.data() + at, &n, 4);
  std::memcpy(out.data() + at + 4, s.data(), n);
}

}  // namespace

absl::Status WriteBlobFile(const std::string& path, const BlobSpec& spec, const WriteFault& fault) {
  const size_t n = spec.grid.size();
  const size_t nt = spec.times_unix_s.size();
  if (n == 0 || nt == 0) return absl::InvalidArgumentError("blob has an empty grid or no times");
  const auto grid_ok =
      LonLatGrid::Create(spec.grid.lon0_deg, spec.grid.lat0_deg, spec.grid.dlon_deg,
                         spec.grid.dlat_deg, spec.grid.nlon, spec.grid.nlat, spec.grid.metric);
  if (!grid_ok.ok()) return grid_ok.status();
  if (spec.mask.size() != n) return absl::InvalidArgumentError("blob mask does not match grid");
  for (const auto& f : spec.fields) {
    if (f.size() != n * nt) {
      return absl::InvalidArgumentError(
          absl::StrFormat("blob field has %d values, expected %d x %d", f.size(), nt, n));
    }
  }
  std::vector<uint8_t> meta;
  for (const auto& [k, v] : spec.meta) {
    PutString(meta, k);
    PutString(meta, v);
  }

  BlobHeader h;
  std::memset(&h, 0, sizeof(h));
  std::memcpy(h.magic, kMagic, sizeof(kMagic));
  h.version = kBlobFormatVersion;
  h.kind = static_cast<uint32_t>(spec.kind);
  h.dtype = static_cast<uint32_t>(BlobDtype::kFloat32);
  h.num_fields = static_cast<uint32_t>(spec.fields.size());
  h.num_times = static_cast<uint32_t>(nt);
  h.nlon = static_cast<uint32_t>(spec.grid.nlon);
  h.nlat = static_cast<uint32_t>(spec.grid.nlat);
  h.metric = spec.grid.metric == Metric::kPlanar ? 1 : 0;
  h.lon0_deg = spec.grid.lon0_deg;
  h.lat0_deg = spec.grid.lat0_deg;
  h.dlon_deg = spec.grid.dlon_deg;
  h.dlat_deg = spec.grid.dlat_deg;
  h.times_offset = kBlobHeaderSize;
  h.fields_offset = AlignUp(h.times_offset + nt * sizeof(double));
  h.mask_offset = AlignUp(h.fields_offset + spec.fields.size() * n * nt * sizeof(float));
  h.meta_offset = AlignUp(h.mask_offset + n);
  h.meta_size = meta.size();
  h.file_size = h.meta_offset + meta.size();

  std::vector<uint8_t> image(h.file_size, 0);
  std::memcpy(image.data() + h.times_offset, spec.times_unix_s.data(), nt * sizeof(double));
  for (size_t f = 0; f < spec.fields.size(); ++f) {
    std::memcpy(image.data() + h.fields_offset + f * n * nt * sizeof(float), spec.fields[f].data(),
                n * nt * sizeof(float));
  }
  std::memcpy(image.data() + h.mask_offset, spec.mask.data(), n);
  if (!meta.empty()) std::memcpy(image.data() + h.meta_offset, meta.data(), meta.size());
  h.payload_checksum = Xxh64(image.data() + kBlobHeaderSize, h.file_size - kBlobHeaderSize);
  h.header_checksum = Xxh64(&h, kHeaderChecksumSpan);
  std::memcpy(image.data(), &h, sizeof(h));

  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return WriteError(errno, path);
  size_t done = 0;
  constexpr size_t kChunk = size_t{8} << 20;
  while (done < image.size()) {
    if (fault) {
      if (const int err = fault(done); err != 0) {
        ::close(fd);
        return WriteError(err, path);
      }
    }
    const size_t want = std::min(kChunk, image.size() - done);
    const ssize_t got = ::write(fd, image.data() + done, want);
    if (got < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return WriteError(err, path);
    }
    done += static_cast<size_t>(got);
  }
  if (::close(fd) != 0) return WriteError(errno, path);
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<const MappedBlob>> MappedBlob::Open(const std::string& path,
                                                                   bool verify_payload) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return absl::NotFoundError(absl::StrCat("cannot open blob ", path, ": ", std::strerror(errno)));
  }
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return absl::InternalError(absl::StrCat("cannot stat blob ", path, ": ", std::strerror(err)));
  }
  const size_t size = static_cast<size_t>(st.st_size);
  if (size < kBlobHeaderSize) {
    ::close(fd);
    return Corrupt(path, absl::StrFormat("file has %d bytes, shorter than the header", size));
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_SHARED | MAP_POPULATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) {
    return absl::InternalError(absl::StrCat("cannot map blob ", path, ": ", std::strerror(errno)));
  }
  std::shared_ptr<MappedBlob> blob(new MappedBlob());
  blob->path_ = path;
  blob->base_ = static_cast<const uint8_t*>(map);
  blob->size_ = size;
  const auto* h = reinterpret_cast<const BlobHeader*>(blob->base_);
  blob->header_ = h;

  if (std::memcmp(h->magic, kMagic, sizeof(kMagic)) != 0) return Corrupt(path, "bad magic");
  if (h->version != kBlobFormatVersion) {
    return absl::DataLossError(absl::StrFormat("blob %s has format version %d; this build reads %d",
                                               path, h->version, kBlobFormatVersion));
  }
  if (Xxh64(h, kHeaderChecksumSpan) != h->header_checksum) {
    return Corrupt(path, "header checksum mismatch");
  }
  if (h->file_size != size) {
    return Corrupt(path, absl::StrFormat("file has %d bytes, header says %d", size, h->file_size));
  }
  if (h->dtype != static_cast<uint32_t>(BlobDtype::kFloat32)) return Corrupt(path, "bad dtype");
  absl::StatusOr<LonLatGrid> grid = LonLatGrid::Create(
      h->lon0_deg, h->lat0_deg, h->dlon_deg, h->dlat_deg, static_cast<int>(h->nlon),
      static_cast<int>(h->nlat), h->metric == 1 ? Metric::kPlanar : Metric::kSphere);
  if (!grid.ok()) return Corrupt(path, std::string(grid.status().message()));
  blob->grid_ = *grid;
  const uint64_t n = grid->size();
  const uint64_t nt = h->num_times;
  const auto section_ok = [&](uint64_t off, uint64_t len) {
    return off % kBlobAlignment == 0 && off >= kBlobHeaderSize && off <= size && len <= size - off;
  };
  if (nt == 0 || !section_ok(h->times_offset, nt * 8) ||
      !section_ok(h->fields_offset, h->num_fields * n * nt * 4) || !section_ok(h->mask_offset, n) ||
      !section_ok(h->meta_offset, h->meta_size)) {
    return Corrupt(path, "section outside the file");
  }
  if (verify_payload) {
    const uint64_t sum = Xxh64(blob->base_ + kBlobHeaderSize, size - kBlobHeaderSize);
    if (sum != h->payload_checksum) {
      return Corrupt(path,
                     absl::StrFormat("payload checksum mismatch (stored %016x, computed %016x)",
                                     h->payload_checksum, sum));
    }
  }
  blob->times_ = {reinterpret_cast<const double*>(blob->base_ + h->times_offset), nt};
  blob->mask_ = {blob->base_ + h->mask_offset, n};
  const uint8_t* p = blob->base_ + h->meta_offset;
  const uint8_t* const end = p + h->meta_size;
  const auto get = [&](std::string* s) {
    uint32_t len;
    if (end - p < 4) return false;
    std::memcpy(&len, p, 4);
    p += 4;
    if (static_cast<uint64_t>(end - p) < len) return false;
    s->assign(reinterpret_cast<const char*>(p), len);
    p += len;
    return true;
  };
  while (p < end) {
    std::string k, v;
    if (!get(&k) || !get(&v)) return Corrupt(path, "bad meta section");
    blob->meta_.emplace_back(std::move(k), std::move(v));
  }
  return std::shared_ptr<const MappedBlob>(std::move(blob));
}

MappedBlob::~MappedBlob() {
  if (base_ != nullptr) ::munmap(const_cast<uint8_t*>(base_), size_);
}

std::span<const float> MappedBlob::field(int f) const {
  const size_t count = grid_.size() * header_->num_times;
  const auto* p = reinterpret_cast<const float*>(base_ + header_->fields_offset);
  return {p + static_cast<size_t>(f) * count, count};
}

std::string MappedBlob::MetaValue(const std::string& key) const {
  for (const auto& [k, v] : meta_) {
    if (k == key) return v;
  }
  return "";
}

}  // namespace hh::storage
