// Writing a file so that readers see either the old file or the complete new one: the data go
// to a temporary file in the target's folder, which is renamed over the target when complete.
#pragma once

#include <functional>
#include <string>

namespace vdbmarch::io {

/// Calls write(tempPath) to produce the file, then renames it to `path`. If write throws or
/// the rename fails, the temporary file is removed, `path` is untouched, and IoError is thrown
/// (or write's exception rethrown).
void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Throws IoError unless a file can be created beside `path` (its folder exists and is
/// writable, and `path` is not a folder). Leaves nothing behind.
void checkCanCreate(const std::string& path);

/// Writes text atomically.
void writeTextAtomically(const std::string& path, const std::string& text);

}  // namespace vdbmarch::io
