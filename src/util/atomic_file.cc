#include "util/atomic_file.h"

#include "util/error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>

namespace eogs::util {

namespace fs = std::filesystem;

std::string TemporaryPathFor(const std::string& path) {
  const fs::path p(path);
  fs::path name = p.filename();
  name += ".tmp" + std::to_string(getpid());
  return (p.parent_path() / name).string();
}

void CommitTemporary(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) {
    fs::remove(from, ec);
    throw IoError("io: cannot write '" + to + "': " + ec.message());
  }
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = TemporaryPathFor(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    throw IoError("io: cannot write '" + path + "': " + std::strerror(errno));
  }
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int saved_errno = errno;
  const bool flushed = std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!written || !flushed || !closed) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw IoError("io: cannot write '" + path +
                  "': " + std::strerror(written ? errno : saved_errno));
  }
  CommitTemporary(tmp, path);
}

}  // namespace eogs::util
