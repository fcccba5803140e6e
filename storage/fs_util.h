// Small POSIX file-system helpers shared by storage/ (no exceptions, absl::Status errors).
//
// Contract: ListDirectory returns the entry names of a directory (without "." and ".."), in no
// particular order. FsyncPath opens a file or directory read-only and fsyncs it. MakeDir
// succeeds if the directory exists already. AbsolutePath makes a path absolute against the
// current directory and normalises it lexically (no symlink resolution). WriteFileAtomically
// writes PATH.tmp, fsyncs it and renames it over PATH, so a reader sees the old or the new
// contents, never a part (the .tmp is removed on failure). PublishFileDurably creates DIR, has
// `write` write DIR/FILE.tmp, fsyncs it, renames it to DIR/FILE and fsyncs DIR: once it returns
// the absolute path, the file survives a crash; before, no file named FILE exists.
#ifndef HITCHHIKE_STORAGE_FS_UTIL_H_
#define HITCHHIKE_STORAGE_FS_UTIL_H_

#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace hh::storage {

// InternalError "<what>: <strerror(errno)>".
absl::Status ErrnoError(const std::string& what);
absl::StatusOr<std::vector<std::string>> ListDirectory(const std::string& dir);
absl::Status FsyncPath(const std::string& path, bool directory);
absl::Status MakeDir(const std::string& path);
absl::StatusOr<std::string> AbsolutePath(const std::string& path);
absl::Status WriteFileAtomically(const std::string& path, const std::string& contents);
absl::StatusOr<std::string> PublishFileDurably(
    const std::string& dir, const std::string& file,
    const std::function<absl::Status(const std::string& tmp_path)>& write);

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_FS_UTIL_H_
