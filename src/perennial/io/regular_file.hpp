#pragma once
// Input files must be regular files: a FIFO blocks the reader, /dev/zero or /dev/urandom never end, a
// directory reads as empty or fails obscurely. Every file reader calls this before opening its input.
#include <filesystem>
#include <string_view>

namespace perennial::io {

/// Throws perennial::InputError "<path>: <what> is not a regular file (a FIFO)" when `path` exists and
/// (after following symbolic links) is a directory, FIFO, device or socket. A missing file passes: the
/// caller's own open reports it.
void require_regular_file(const std::filesystem::path& path, std::string_view what);

}  // namespace perennial::io
