#pragma once
// The demo's report (issue 16): `index.html` in the demo's folder — its pictures, side by side
// with their captions, the parallax animation, and every figure of summary.json in tables, the
// timings apart — and `metrics.json` (the figures). Plain HTML and CSS, no script, nothing
// fetched: the folder opens as it is.

#include <filesystem>
#include <initializer_list>

#include <nlohmann/json.hpp>

namespace lfd::cli {

void WriteDemoReport(const std::filesystem::path& folder, const nlohmann::json& summary);

// The member of `summary` at `path` (object keys), or null where the path is not there.
const nlohmann::json& SummaryAt(const nlohmann::json& summary, std::initializer_list<const char*> path);

}  // namespace lfd::cli
