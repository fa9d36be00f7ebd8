#include "perennial/core/version.hpp"

namespace perennial {
const char* version() { return PERENNIAL_VERSION; }
}  // namespace perennial
