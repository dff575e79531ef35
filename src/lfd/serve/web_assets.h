#pragma once
// The viewer's page files (web/), compiled into lfd.
#include <string>

namespace lfd {

// The file's text; InputError when web/ has no such file.
std::string WebAsset(const std::string& name);

}  // namespace lfd
