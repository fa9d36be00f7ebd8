#pragma once

namespace perennial {
/// The library's version string (the CMake project version).
const char* version();
}  // namespace perennial
