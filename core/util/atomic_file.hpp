#pragma once
// Atomic file writes: write to a temporary file in the same folder, fsync it, rename it over the
// target, fsync the folder. A reader sees the old file or the new one, never a part of either.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace md {

// Writes `bytes` to `path` atomically. Throws IoError naming the path and the OS reason (for
// example "No space left on device" or "Permission denied"); on failure the old file is untouched
// and no temporary file is left behind.
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);

// For writers that need a path (OpenEXR, OpenCV): `writer` writes the temporary path it is given;
// the result is then fsynced and renamed over `path`. Exceptions from `writer` propagate after the
// temporary file is removed.
void writeFileAtomicWith(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp)>& writer);

// True for the temporary file an atomic write makes beside its target (".<name>.tmp-<pid>-<n>"): one
// that is still there was left by an interrupted write and never became a file.
bool isAtomicWriteTemporary(const std::filesystem::path& path);

// Appends one line to `path` and fsyncs it (the session journal). Creates the file if needed.
void appendLineDurable(const std::filesystem::path& path, std::string_view line);

// Reads a whole file; throws IoError naming the path if it cannot.
std::string readFile(const std::filesystem::path& path);

// Test hook: when set, every atomic write first asks it how many bytes the "disk" still has; a
// write that needs more fails with ENOSPC exactly like a full disk. Pass nullptr to clear.
using DiskSpaceHook = std::function<long long(const std::filesystem::path&)>;
void setDiskSpaceHookForTesting(DiskSpaceHook hook);

}  // namespace md
