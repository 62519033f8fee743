#pragma once
// Files are written to a temporary name in the target's folder and renamed over the target only
// once complete, so a crash or a kill never leaves a partial file under the target name.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace come {

// Calls `write` with a binary stream on a temporary file, flushes and fsyncs it, then renames it
// to `path`. Throws std::runtime_error naming the path on any failure (the temporary is removed).
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// Calls `fill` with a new, empty sibling folder of `dir`, then renames it to `dir` (removing a
// previous `dir`), so `dir` is only replaced by a complete folder. When `fill` throws, the
// temporary folder is removed and `dir` is left as it was.
void replaceDirectoryAtomically(const std::filesystem::path& dir,
                                const std::function<void(const std::filesystem::path&)>& fill);

// Reads a whole file, refusing files larger than `maxBytes` with an error naming the file.
std::string readFileLimited(const std::filesystem::path& path, size_t maxBytes);

}  // namespace come
