#pragma once
// The lfd version (the CMake project version), for --version and the output marker.

namespace lfd {

const char* LfdVersion();

}  // namespace lfd
