// Writing files so that a reader never sees a half-written one: write to a temporary name in the
// same folder, flush, then rename over the destination.
#pragma once

#include <string>

namespace eogs::util {

// A temporary path beside `path` (same folder, so rename is atomic).
std::string TemporaryPathFor(const std::string& path);

// Writes `content` to `path` atomically. Throws IoError "io: cannot write '<path>': <reason>"
// (missing folder, permissions, disk full); on failure nothing is left at `path` or beside it.
void WriteFileAtomically(const std::string& path, const std::string& content);

// Renames `from` to `to` (replacing it); throws IoError and removes `from` on failure.
void CommitTemporary(const std::string& from, const std::string& to);

}  // namespace eogs::util
