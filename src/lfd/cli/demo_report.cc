#include "lfd/cli/demo_report.h"

#include <string>
#include <vector>

#include <fmt/format.h>

#include "lfd/util/output_files.h"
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
  std::string file, caption;
};

std::string EyeText(const nlohmann::json& eye) {
  if (!eye.contains("eye_mm") || eye["eye_mm"].size() != 3) return "eye";
  return fmt::format("eye ({:.0f}, {:.0f}, {:.0f}) mm", eye["eye_mm"][0].get<double>(), eye["eye_mm"][1].get<double>(),
                     eye["eye_mm"][2].get<double>());
}

std::string Scores(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("psnr") || !j.contains("ssim")) return "";
  return fmt::format("{:.2f} dB, SSIM {:.3f}", j["psnr"].get<double>(), j["ssim"].get<double>());
}

// The report's sections: each picture the demo wrote, captioned with its figures.
std::vector<std::pair<std::string, std::vector<Picture>>> Sections(const nlohmann::json& summary) {
  std::vector<std::pair<std::string, std::vector<Picture>>> sections;
  sections.push_back({"The display", {{"display_geometry.png", "top view: screen, modules, mirrors, observer line and rays"}}});
  sections.push_back({"Ray-traced truth",
                      {{"view_centre.png", "the scene from the central observer (pinhole through the screen)"},
                       {"modules_sheet.png", "nine of the display's module images, left to right, ray traced along their rendering rays"},
                       {"depth_sheet.png", "their depth (turbo: near red, far blue, over ± the comfortable depth)"}}});
  std::vector<Picture> eyes, conversion;
  const nlohmann::json& truth_eyes = SummaryAt(summary, {"emulated_vs_pinhole"});
  const nlohmann::json& plain_eyes = SummaryAt(summary, {"plain_conversion", "eyes"});
  const nlohmann::json& aif_eyes = SummaryAt(summary, {"all_in_focus_conversion", "eyes"});
  for (size_t k = 0; k < truth_eyes.size(); ++k) {
    const nlohmann::json& e = truth_eyes[k];
    eyes.push_back({fmt::format("eyes/eye_{}_pinhole_vs_emulated.png", k),
                    fmt::format("{}: pinhole | emulated from the ray-traced module images — {:.2f} dB, SSIM {:.3f}", EyeText(e),
                                e.value("psnr", 0.0), e.value("ssim", 0.0))});
    if (k < plain_eyes.size() && k < aif_eyes.size()) {
      conversion.push_back({fmt::format("eyes/eye_{}_truth_vs_plain_vs_all_in_focus.png", k),
                            fmt::format("{}: emulated truth | plain ({}) | all-in-focus ({})", EyeText(e), Scores(plain_eyes[k]["vs_truth"]),
                                        Scores(aif_eyes[k]["vs_truth"]))});
    }
  }
  sections.push_back({"Emulated views beside the truth", eyes});
  const nlohmann::json& depth_picture = SummaryAt(summary, {"all_in_focus_conversion", "depth_picture"});
  if (depth_picture.is_string()) conversion.push_back({depth_picture.get<std::string>(), "the central module's depth: found by all-in-focus | true"});
  sections.push_back({"Conversion: plain and all-in-focus, against the truth", conversion});
  const nlohmann::json& row = SummaryAt(summary, {"retargeting", "table_4_1_blur_model"});
  std::string table_row;
  for (const auto& [mode, v] : row.items()) table_row += fmt::format("{}{} SSIM {:.4f}", table_row.empty() ? "" : ", ", mode, v.value("ssim", 0.0));
  sections.push_back({"Depth retargeting",
                      {{"retarget/curves.png", "retargeting functions: linear, log, adaptive (shading: saliency)"},
                       {"retarget/histograms.png", "the scene's depth histogram, then after each function"},
                       {"retarget/adaptive_central_truth_vs_emulated.png", "adaptive retargeting, central eye: placed truth | emulated"},
                       {"", "central view through the s(z) blur model (thesis Table 4.1): " + table_row}}});
  const nlohmann::json& optical = SummaryAt(summary, {"retargeting", "adaptive_optical"});
  if (optical.is_object()) {
    sections.back().second.push_back({"", fmt::format("adaptive, the module images traced through the function and emulated: SSIM {:.4f}, RMSE {:.2f}",
                                                      optical.value("ssim", 0.0), optical.value("rmse", 0.0))});
  }
  const nlohmann::json& used = SummaryAt(summary, {"data_reduction", "used_fraction"});
  sections.push_back({"Data reduction",
                      {{"reduction/masks.png", used.is_number() ? fmt::format("usage masks: the display reads {:.1f}% of the camera pixels", 100 * used.get<double>())
                                                                : "usage masks: which camera pixels the display uses"}}});
  const nlohmann::json& coded = SummaryAt(summary, {"data_reduction", "coded_bytes_per_frame"});
  const nlohmann::json& psnr = SummaryAt(summary, {"data_reduction", "end_to_end_psnr_db"});
  if (coded.is_number() && psnr.is_number()) {
    sections.back().second.push_back({"", fmt::format("the used pixels packed and H.264 coded: {:.1f} KB a frame, {:.2f} dB end to end after decoding and conversion",
                                                      coded.get<double>() / 1e3, psnr.get<double>())});
  }
  const nlohmann::json& live = SummaryAt(summary, {"live_cluster"});
  if (live.is_object() && live.contains("nodes")) {
    std::vector<Picture> lines;
    for (const auto& n : live["nodes"]) {
      const nlohmann::json& median = SummaryAt(n, {"latency", "median_ms"});
      lines.push_back({"", fmt::format("node {}: {} frames rendered, {} lost, latency median {}", n.value("node", 0), n.value("rendered", 0),
                                       n.value("lost", 0), median.is_number() ? fmt::format("{:.0f} ms", median.get<double>()) : "—")});
    }
    sections.push_back({"Live cluster: a front end and two render nodes", lines});
  }
  return sections;
}

}  // namespace

const nlohmann::json& SummaryAt(const nlohmann::json& summary, std::initializer_list<const char*> path) {
  static const nlohmann::json missing;
  const nlohmann::json* at = &summary;
  for (const char* k : path) {
    if (!at->is_object() || !at->contains(k)) return missing;
    at = &(*at)[k];
  }
  return *at;
}

void WriteDemoReport(const std::filesystem::path& folder, const nlohmann::json& summary) {
  const auto sections = Sections(summary);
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
      if (p.file.empty()) {
        figures += fmt::format("<p>{}</p>\n", Escape(p.caption));
        continue;
      }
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
