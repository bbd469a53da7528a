// SPDX-License-Identifier: MIT
// sora::sim_io — output files that never destroy anything.
//
// An OutputFile writes to a temporary file next to its destination
// ("<path>.sora-tmp-<pid>-<n>") and renames it into place only on commit(),
// so a run that fails half-way leaves no partial file and the previous
// result untouched; a destination that is a symlink is resolved first (the
// link's target is replaced, the link stays). A destination that exists and
// is not a regular file (/dev/null, /dev/stdout, a pipe) is written directly:
// it cannot be replaced atomically, and there is nothing there to clobber.
//
// check_distinct_files refuses an output that is the same file as an input
// or as another output (same device and inode, through any symlink or
// relative path; for a file that does not exist yet, the same directory and
// name).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "sora/status.hpp"

namespace sora::sim_io {

class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  /// Removes the temporary file unless commit() succeeded.
  ~OutputFile();

  /// Creates the temporary file. Returns ok; unavailable (`why` says why:
  /// no such directory, no permission) with nothing created.
  [[nodiscard]] Status open(const std::string& path, std::string& why);
  /// The stream to write to (nullptr before open() or after commit/abandon).
  std::FILE* file() const { return f_; }
  /// Flushes, closes and renames into place. Returns ok; unavailable when
  /// any write, the close or the rename failed (the temporary file is
  /// removed and the destination left as it was).
  [[nodiscard]] Status commit(std::string& why);
  /// Closes and removes the temporary file (the destination is untouched).
  void abandon();
  const std::string& path() const { return path_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;    // as given, for messages
  std::string target_;  // where the file goes (a symlink resolved)
  std::string temp_;    // empty when writing directly
};

/// One file a run reads or writes, for check_distinct_files.
struct NamedFile {
  std::string option;  ///< e.g. "--trace", "--csv"
  std::string path;
  bool output = false;
};

/// Returns ok when no output is the same file as an input or another output
/// (see above); invalid_argument otherwise, with `why` naming both options.
[[nodiscard]] Status check_distinct_files(const std::vector<NamedFile>& files, std::string& why);

}  // namespace sora::sim_io
