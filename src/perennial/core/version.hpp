#pragma once

namespace perennial {
/// The library's version string (the CMake project version).
const char* version();
/// The commit the library was built from (12 hex digits, "-dirty" with uncommitted changes), or "unknown".
const char* git_revision();
}  // namespace perennial
