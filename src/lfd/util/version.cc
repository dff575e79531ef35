#include "lfd/util/version.h"

namespace lfd {

const char* LfdVersion() { return LFD_VERSION_STRING; }

}  // namespace lfd
