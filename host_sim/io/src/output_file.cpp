// SPDX-License-Identifier: MIT
#include "sora/sim_io/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

namespace sora::sim_io {

namespace {

std::string dir_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The identity of a path: device and inode of the file, or, for a file that
// does not exist yet, of its directory plus its name.
struct Identity {
  bool known = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string name;  // empty for an existing file
  bool operator==(const Identity& o) const {
    return known && o.known && dev == o.dev && ino == o.ino && name == o.name;
  }
};

Identity identity_of(const std::string& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    // /dev/null and the like: writing twice there destroys nothing.
    if (!S_ISREG(st.st_mode)) return id;
    id.known = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    return id;
  }
  if (::stat(dir_of(path).c_str(), &st) == 0) {
    id.known = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.name = base_of(path);
  }
  return id;
}

}  // namespace

OutputFile::~OutputFile() {
  abandon();
}

Status OutputFile::open(const std::string& path, std::string& why) {
  abandon();
  path_ = path;
  target_ = path;
  temp_.clear();
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) {
      why = path + ": cannot create: is a directory";
      return Status::unavailable;
    }
    f_ = std::fopen(path.c_str(), "wb");  // a device or pipe: written as it is
    if (f_ == nullptr) {
      why = path + ": cannot create: " + std::strerror(errno);
      return Status::unavailable;
    }
    return Status::ok;
  }
  struct stat lst {};
  if (::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
    char resolved[PATH_MAX];
    if (::realpath(path.c_str(), resolved) != nullptr) target_ = resolved;
  }
  // One name per process and call: O_EXCL never opens someone else's file.
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string temp = target_ + ".sora-tmp-" + std::to_string(::getpid()) + "-" +
                             std::to_string(counter.fetch_add(1));
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EEXIST) continue;
      why = path + ": cannot create: " + std::strerror(errno);
      return Status::unavailable;
    }
    f_ = ::fdopen(fd, "wb");
    if (f_ == nullptr) {
      why = path + ": cannot create: " + std::strerror(errno);
      ::close(fd);
      ::unlink(temp.c_str());
      return Status::unavailable;
    }
    temp_ = temp;
    return Status::ok;
  }
  why = path + ": cannot create a temporary file next to it";
  return Status::unavailable;
}

Status OutputFile::commit(std::string& why) {
  if (f_ == nullptr) {
    why = path_ + ": not open";
    return Status::unavailable;
  }
  const bool bad = std::ferror(f_) != 0;
  const bool close_failed = std::fclose(f_) != 0;
  f_ = nullptr;
  if (bad || close_failed) {
    why = path_ + ": write failed";
    if (!temp_.empty()) ::unlink(temp_.c_str());
    temp_.clear();
    return Status::unavailable;
  }
  if (!temp_.empty() && std::rename(temp_.c_str(), target_.c_str()) != 0) {
    why = path_ + ": cannot replace: " + std::strerror(errno);
    ::unlink(temp_.c_str());
    temp_.clear();
    return Status::unavailable;
  }
  temp_.clear();
  return Status::ok;
}

void OutputFile::abandon() {
  if (f_ != nullptr) {
    std::fclose(f_);
    f_ = nullptr;
  }
  if (!temp_.empty()) {
    ::unlink(temp_.c_str());
    temp_.clear();
  }
}

Status check_distinct_files(const std::vector<NamedFile>& files, std::string& why) {
  std::vector<Identity> ids;
  ids.reserve(files.size());
  for (const NamedFile& f : files) ids.push_back(identity_of(f.path));
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!files[i].output) continue;
    for (std::size_t j = 0; j < files.size(); ++j) {
      if (j == i || (files[j].output && j > i) || !(ids[i] == ids[j])) continue;
      why = files[i].option + " " + files[i].path + " is the same file as " + files[j].option +
            " " + files[j].path + (files[j].output ? "" : ": it would destroy the input") +
            " (give each output its own file)";
      return Status::invalid_argument;
    }
  }
  return Status::ok;
}

}  // namespace sora::sim_io
