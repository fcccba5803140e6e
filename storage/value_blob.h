// ValueFunction <-> blob (kind kValueFunction, one field of J slices, mask = obstacles), and
// the on-disk store of published value functions.
//
// Contract:
// - WriteValueBlob stores the grid, slice times, J slices (float32, +inf at obstacles), the
//   obstacle mask and every ValueMeta field, plus `extra` metadata (e.g. the mission name and
//   value version). ValueFromBlob gives back a ValueFunction that points into the mapping
//   (no copy; the mapping lives as long as any copy of the ValueFunction) with the same grid,
//   times, slices, mask and meta, bit for bit.
// - PublishValueBlob writes DIR/<file>.tmp, fsyncs it, renames it to DIR/<file> and fsyncs DIR:
//   after it returns OK the file survives a crash; before, no file named <file> exists (a
//   leftover *.tmp is garbage the caller may remove). Published files are never rewritten.
#ifndef HITCHHIKE_STORAGE_VALUE_BLOB_H_
#define HITCHHIKE_STORAGE_VALUE_BLOB_H_

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/hj/value_function.h"
#include "storage/blob.h"

namespace hh::storage {

absl::Status WriteValueBlob(const std::string& path, const ValueFunction& vf,
                            const BlobMeta& extra = {}, const WriteFault& fault = nullptr);
absl::StatusOr<ValueFunction> ValueFromBlob(std::shared_ptr<const MappedBlob> blob);

// Writes `vf` to dir/file atomically and durably (see above); returns the absolute path.
absl::StatusOr<std::string> PublishValueBlob(const std::string& dir, const std::string& file,
                                             const ValueFunction& vf, const BlobMeta& extra = {},
                                             const WriteFault& fault = nullptr);

// Opens, verifies (payload checksum included) and maps a published value blob.
absl::StatusOr<ValueFunction> LoadValueBlob(const std::string& path);

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_VALUE_BLOB_H_
