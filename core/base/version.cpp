#include "core/base/version.hpp"

#ifndef DOBLAB_VERSION
#define DOBLAB_VERSION "unknown"
#endif

namespace doblab {
const char* version() { return DOBLAB_VERSION; }
}  // namespace doblab
