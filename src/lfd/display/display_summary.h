#pragma once
// What `lfd display info` reports about a display.

#include <string>

#include <nlohmann/json.hpp>

#include "lfd/display/display.h"

namespace lfd {

// One object; the keys are listed in docs/cli.md.
nlohmann::json DisplaySummaryJson(const Display& display);
// The same figures as aligned text lines for people.
std::string DisplaySummaryText(const Display& display);

}  // namespace lfd
