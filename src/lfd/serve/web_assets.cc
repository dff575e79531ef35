#include "lfd/serve/web_assets.h"

#include "lfd/serve/web_assets_data.h"
#include "lfd/util/error.h"

namespace lfd {

std::string WebAsset(const std::string& name) {
  for (const EmbeddedFile& f : kWebAssets) {
    if (name == f.name) return std::string(f.text);
  }
  throw InputError("web/" + name + " is not part of this lfd");
}

}  // namespace lfd
