// doblab's version: `git describe --always --dirty` at configure time (DOBLAB_VERSION), or the
// CMake project version outside a git checkout.
#pragma once

namespace doblab {
const char* version();
}
