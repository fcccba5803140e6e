// Content hashes for storage: XXH64 (xxHash, 64-bit, seed 0), implemented here from the public
// specification so that storage has no extra dependency.
//
// Contract:
// - Xxh64(data, size) equals the reference XXH64(data, size, 0) bit for bit (tested against the
//   reference library's published values).
// - HashFiles(paths) is the content hash of a forecast cycle: XXH64 over the sequence
//   (size_i, XXH64(file_i)) as little-endian u64 pairs, for the files in the given order, printed
//   as 16 lower-case hex digits. Order matters; renaming a file does not change the hash.
// - XXH64 is a checksum, not a cryptographic hash: it detects corruption and identical uploads,
//   not tampering.
#ifndef HITCHHIKE_STORAGE_HASH_H_
#define HITCHHIKE_STORAGE_HASH_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace hh::storage {

uint64_t Xxh64(const void* data, size_t size, uint64_t seed = 0);

// 16 lower-case hex digits.
std::string HashToHex(uint64_t h);

// XXH64 of one file's bytes.
absl::StatusOr<uint64_t> HashFile(const std::string& path);
// Content hash of a cycle (see the contract), as hex.
absl::StatusOr<std::string> HashFiles(const std::vector<std::string>& paths);

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_HASH_H_
