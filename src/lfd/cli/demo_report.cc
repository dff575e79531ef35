#include "lfd/cli/demo_report.h"

#include <string>
#include <vector>

#include <fmt/format.h>

#include "lfd/util/file_io.h"
#include "lfd/util/json.h"

namespace lfd::cli {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Every number and short string of the summary, by its path ("plain_conversion.table_build_s").
void Flatten(const nlohmann::json& j, const std::string& path, std::vector<std::pair<std::string, std::string>>* rows) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) Flatten(v, path.empty() ? k : path + "." + k, rows);
  } else if (j.is_array()) {
    if (j.size() <= 6 && std::all_of(j.begin(), j.end(), [](const nlohmann::json& e) { return e.is_number(); })) {
      rows->emplace_back(path, j.dump());
      return;
    }
    for (size_t i = 0; i < j.size() && i < 64; ++i) Flatten(j[i], fmt::format("{}[{}]", path, i), rows);
  } else if (j.is_number_float()) {
    rows->emplace_back(path, fmt::format("{:.4g}", j.get<double>()));
  } else if (j.is_number() || j.is_boolean()) {
    rows->emplace_back(path, j.dump());
  } else if (j.is_string() && j.get<std::string>().size() <= 80) {
    rows->emplace_back(path, j.get<std::string>());
  }
}

struct Picture {
  const char* file;
  const char* caption;
};

}  // namespace

void WriteDemoReport(const std::filesystem::path& folder, const nlohmann::json& summary) {
  const std::vector<std::pair<const char*, std::vector<Picture>>> sections = {
      {"The display", {{"display_geometry.png", "top view: screen, modules, mirrors, observer line and rays"}}},
      {"Ray-traced truth", {{"view_centre.png", "the scene from the central observer (pinhole through the screen)"}}},
      {"Emulated views beside the truth",
       {{"eyes/eye_0_pinhole_vs_emulated.png", "leftmost eye: pinhole | emulated from the ray-traced module images"},
        {"eyes/eye_2_pinhole_vs_emulated.png", "central eye"},
        {"eyes/eye_4_pinhole_vs_emulated.png", "rightmost eye"}}},
      {"Conversion: plain and all-in-focus",
       {{"eyes/eye_2_truth_vs_plain.png", "central eye: truth | plain conversion"},
        {"eyes/eye_2_truth_vs_plain_vs_all_in_focus.png", "central eye: truth | plain | all-in-focus"},
        {"all_in_focus/depth_module_036_found_vs_true.png", "central module's depth: found by all-in-focus | true"}}},
      {"Depth retargeting",
       {{"retarget/curves.png", "retargeting functions (none, linear, adaptive)"},
        {"retarget/histograms.png", "the scene's depth histogram and saliency"},
        {"retarget/adaptive_central_truth_vs_emulated.png", "adaptive retargeting, central eye: truth | emulated"}}},
      {"Data reduction", {{"reduction/masks.png", "usage masks: which camera pixels the display uses"}}},
  };
  std::string html = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>lfd demo report</title>
<style>
body { font-family: system-ui, sans-serif; margin: 2em; background: #15171c; color: #e8e8e8; max-width: 1400px; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #333; }
figure { display: inline-block; margin: 0.5em 1em 0.5em 0; vertical-align: top; }
img, video { max-width: 660px; background: #000; display: block; }
figcaption { color: #aab; font-size: 0.9em; max-width: 660px; }
table { border-collapse: collapse; font-size: 0.9em; } td, th { padding: 2px 10px; border-bottom: 1px solid #2a2d35; text-align: left; }
td.v { font-family: ui-monospace, monospace; }
</style></head><body>
<h1>lfd demo report</h1>
)";
  html += fmt::format("<p>{} — summary.json and metrics.json beside this page hold every figure.</p>\n",
                      Escape(summary.contains("display") && summary["display"].contains("name") ? "display " + summary["display"]["name"].get<std::string>() : "the built-in default"));
  for (const auto& [title, pictures] : sections) {
    std::string figures;
    for (const Picture& p : pictures) {
      if (!std::filesystem::exists(folder / p.file)) continue;
      figures += fmt::format("<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n", p.file, Escape(p.caption), Escape(p.caption));
    }
    if (!figures.empty()) html += fmt::format("<h2>{}</h2>\n{}", title, figures);
  }
  if (std::filesystem::exists(folder / "parallax.mp4")) {
    html += "<h2>Parallax</h2>\n<figure><video src=\"parallax.mp4\" controls loop muted autoplay></video>"
            "<figcaption>50 eyes along the observer line, emulated</figcaption></figure>\n";
  }
  std::vector<std::pair<std::string, std::string>> rows;
  Flatten(summary, "", &rows);
  std::string timings, figures;
  for (const auto& [k, v] : rows) {
    const std::string row = fmt::format("<tr><td>{}</td><td class=\"v\">{}</td></tr>\n", Escape(k), Escape(v));
    (k.ends_with("_s") || k.find("_ms") != std::string::npos ? timings : figures) += row;
  }
  if (!timings.empty()) html += "<h2>Timings per stage</h2>\n<table><tr><th>stage</th><th>seconds / ms</th></tr>\n" + timings + "</table>\n";
  html += "<h2>Figures</h2>\n<table><tr><th>figure</th><th>value</th></tr>\n" + figures + "</table>\n</body></html>\n";
  WriteFileAtomic(folder / "index.html", html);
  WriteJsonFile(folder / "metrics.json", summary);
}

}  // namespace lfd::cli
