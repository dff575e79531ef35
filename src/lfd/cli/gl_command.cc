// lfd gl run / info: an unmodified OpenGL program's frames recorded through liblfd_glwrap.so
// (docs/gl.md).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "lfd/cli/commands.h"
#include "lfd/cli/gl_program.h"
#include "lfd/display/display_json.h"
#include "lfd/gl/gl_replay.h"
#include "lfd/gl/gl_stream.h"
#include "lfd/gl/module_renderer.h"
#include "lfd/gl/reference_render.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/image_io.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/json.h"

namespace lfd::cli {
namespace {

// Beside the lfd binary (both are built into the build folder), unless LFD_GLWRAP says where.
std::filesystem::path WrapperLibrary() {
  if (const char* env = std::getenv("LFD_GLWRAP")) return env;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  LFD_REQUIRE(!ec, "gl run: cannot find the lfd binary's folder ({})", ec.message());
  return self.parent_path() / "liblfd_glwrap.so";
}

nlohmann::json Summary(const std::vector<GlFrame>& frames) {
  std::map<std::string, int64_t> ops;
  std::vector<std::string> unsupported;
  int64_t vertices = 0, lists = 0, draws = 0, programs = 0, resource_bytes = 0;
  for (const GlFrame& f : frames) {
    for (const GlCommand& c : f.commands) {
      ++ops[InfoOf(c.op).name];
      vertices += c.op == GlOp::kVertex;
      lists += c.op == GlOp::kNewList;
      draws += c.op == GlOp::kDrawArrays || c.op == GlOp::kDrawElements;
      programs += c.op == GlOp::kLinkProgram;
      if (c.op == GlOp::kBufferData || c.op == GlOp::kBufferSubData || c.op == GlOp::kTexImage2D || c.op == GlOp::kTexSubImage2D) {
        resource_bytes += static_cast<int64_t>(c.data.size());
      }
      if (c.op == GlOp::kUnsupported) unsupported.push_back(c.data);
    }
  }
  return {{"frames", frames.size()}, {"vertices", vertices}, {"display_lists", lists}, {"shader_draws", draws}, {"programs_linked", programs},
          {"buffer_and_texture_bytes", resource_bytes}, {"ops", ops}, {"unsupported", unsupported}};
}

// Frame `index` of a stream re-rendered for every module of the display, into `folder` in
// render-display's format (module_NNN.png, module_NNN.depth.pfm, render.json).
nlohmann::json RenderModules(const std::vector<GlFrame>& frames, size_t index, const Display& display, std::optional<double> central,
                             const std::string& program, const std::filesystem::path& folder) {
  const EyeFrame frame = ReplayEyeFrame(frames, index);
  ModuleRenderer renderer(display);
  const EyeToDisplay mapping = renderer.SetFrame(frame, central);
  std::filesystem::create_directories(folder);
  ProgressReporter progress("gl modules", display.num_modules());
  Timer timer;
  double rendering = 0;
  for (int m = 0; m < display.num_modules(); ++m) {
    timer.Restart();
    const ModuleRender r = renderer.Render(m);
    rendering += timer.ElapsedSeconds();
    WritePng(folder / fmt::format("module_{:03d}.png", m), r.colour);
    WritePfm(folder / fmt::format("module_{:03d}.depth.pfm", m), r.depth);
    progress.Advance();
  }
  progress.Done();
  for (const std::string& s : renderer.skipped()) spdlog::warn("gl back end: frame {}: not drawn: {}", frame.index, s);
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({mapping.display_from_eye(i, 0), mapping.display_from_eye(i, 1), mapping.display_from_eye(i, 2), mapping.display_from_eye(i, 3)});
  const nlohmann::json render = {{"format", "lfd-display-render"},
                                 {"version", 1},
                                 {"scene", program},
                                 {"display", display.name()},
                                 {"modules", {0, display.num_modules()}},
                                 {"colour", "module_{module:03d}.png"},
                                 {"depth", "module_{module:03d}.depth.pfm"},
                                 {"depth_unit", "display-space z in mm; +inf where nothing was drawn"},
                                 {"gl", {{"frame", frame.index}, {"triangles", frame.triangles.size() + frame.ShaderTriangleCount()}, {"shader_draws", frame.HasShaderDraws()},
                                         {"central_distance", mapping.central_distance}, {"clip_k", {mapping.clip_kx, mapping.clip_ky}},
                                         {"not_drawn", renderer.skipped()},
                                         {"display_from_eye", rows}, {"renderer", renderer.renderer()},
                                         {"module_ms", 1000 * rendering / display.num_modules()}}}};
  WriteJsonFile(folder / "render.json", render);
  return render["gl"];
}

}  // namespace

int64_t StreamGlProgram(const std::vector<std::string>& command, const std::string& endpoint, int64_t frames_wanted, double seconds,
                        const std::string& wrapper);
void AddGlNodeCommand(CLI::App& gl);

namespace {

struct RunArgs {
  std::string out, display, stream;
  std::optional<double> central;
  int frames = 10;
  double seconds = 60;
  std::vector<std::string> command;
};

void RunGl(const RunArgs& a) {
  LFD_REQUIRE(!a.command.empty(), "gl run: no program given; expected `lfd gl run --out DIR -- PROGRAM ARGS…`");
  const std::filesystem::path wrapper = WrapperLibrary();
  LFD_REQUIRE(std::filesystem::exists(wrapper), "gl run: the interposer {} is missing (build the lfd_glwrap target, or set LFD_GLWRAP)",
              wrapper.string());
  if (!a.stream.empty()) {
    const int64_t sent = StreamGlProgram(a.command, a.stream, a.frames, a.seconds, wrapper.string());
    std::printf("%s: %lld frames of %s published\n", a.stream.c_str(), static_cast<long long>(sent), a.command[0].c_str());
    LFD_REQUIRE(sent > 0, "gl run: {} published no frame on {}", a.command[0], a.stream);
    return;
  }
  LFD_REQUIRE(!a.out.empty(), "gl run: give --out DIR (record) or --stream ENDPOINT (live)");
  StagingFolder folder(a.out, output_kind::kGlRecording);
  const std::filesystem::path stream = folder.path() / "stream.lfdgl";
  InterposedProgram program(a.command, wrapper.string(),
                            {{"LFD_GL_STREAM", stream.string()}, {"LFD_GL_FRAMES", std::to_string(a.frames)}});
  // Wait for the stream to be complete (the wrapper renames it into place), the program to
  // end, or the time to run out; then the program is stopped.
  const auto start = std::chrono::steady_clock::now();
  while (!std::filesystem::exists(stream) && !program.Exited() &&
         std::chrono::steady_clock::now() - start < std::chrono::duration<double>(a.seconds)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const bool exited = program.Exited();
  program.Stop();
  if (!std::filesystem::exists(stream)) {
    const std::string how = exited ? program.How() : fmt::format("drew fewer than {} frames in {} s", a.frames, a.seconds);
    std::filesystem::remove(stream.string() + ".partial");
    throw InputError(fmt::format("gl run: {} {} before {} frames were recorded", a.command[0], how, a.frames));
  }
  const std::vector<GlFrame> frames = ReadGlStream(stream.string());
  nlohmann::json summary = Summary(frames);
  if (!a.display.empty()) {
    summary["modules"] = RenderModules(frames, frames.size() - 1, LoadDisplay(a.display), a.central, a.command[0], folder.path() / "modules");
  }
  WriteJsonFile(folder.path() / "stream.json", summary);
  folder.Commit();
  std::printf("%s: %zu frames of %s recorded (%lld vertices, %lld display lists, %lld shader draws, %zu unsupported calls)\n", a.out.c_str(), frames.size(),
              a.command[0].c_str(), static_cast<long long>(summary["vertices"].get<int64_t>()),
              static_cast<long long>(summary["display_lists"].get<int64_t>()), static_cast<long long>(summary["shader_draws"].get<int64_t>()),
              summary["unsupported"].size());
}

struct CompareArgs {
  std::string folder, display = "lfd72", drawn, out;
  std::vector<int> modules = {0, 18, 36, 54, 71};
  bool json = false;
};

// The back end's module images of a recorded frame against the ray tracer's of the same triangles.
void RunCompare(const CompareArgs& a) {
  const std::filesystem::path dir(a.folder);
  const std::vector<GlFrame> frames = ReadGlStream((dir / "stream.lfdgl").string());
  const JsonValue render = JsonValue::Load(dir / "modules" / "render.json");
  const Display display = LoadDisplay(a.display);
  const double central = render.Get("gl").Get("central_distance").AsPositive();
  const EyeFrame frame = ReplayEyeFrame(frames, frames.size() - 1);
  ModuleRenderer renderer(display);
  const EyeToDisplay mapping = renderer.SetFrame(frame, central);
  // A shader program draws on the GPU: what it drew comes from its own account (--drawn).
  LFD_REQUIRE(!frame.HasShaderDraws() || !a.drawn.empty(),
              "gl compare: {}'s frame draws with shader programs; say what it drew with --drawn FILE (gl_core_model_app writes one)", a.folder);
  const Scene scene = a.drawn.empty() ? SceneOfTriangles(frame, mapping) : SceneOfDrawnModel(ReadDrawnModel(a.drawn), mapping, display, frame.clear_colour);
  const RayTracer tracer(scene, *scene.display_from_world);
  nlohmann::json rows = nlohmann::json::array();
  double psnr = 0, dz = 0, mismatch = 0, edge = 0;
  std::optional<StagingFolder> pictures;  // --out: the pictures side by side, staged like every folder
  if (!a.out.empty()) pictures.emplace(a.out, output_kind::kGlComparison);
  for (const int m : a.modules) {
    LFD_REQUIRE(m >= 0 && m < display.num_modules(), "gl compare: module {} is not one of {}'s 0…{}", m, display.name(), display.num_modules() - 1);
    const RenderedImage reference = RenderModule(tracer, display, m);  // one ray a pixel, as GL rasterises
    const ModuleRender back_end = renderer.Render(m);
    const ModuleComparison c = CompareModule(back_end, reference.colour, reference.depth, m);
    if (pictures) {
      WritePng(pictures->path() / fmt::format("back_end_{:03d}.png", m), back_end.colour);
      WritePng(pictures->path() / fmt::format("ray_traced_{:03d}.png", m), reference.colour);
    }
    rows.push_back({{"module", m}, {"psnr_db", c.psnr_db}, {"mean_abs_dz_mm", c.mean_abs_dz_mm}, {"max_abs_dz_mm", c.max_abs_dz_mm},
                    {"coverage_mismatch", c.coverage_mismatch}, {"mean_edge_offset_px", c.mean_edge_offset_px}});
    edge += c.mean_edge_offset_px;
    psnr += c.psnr_db;
    dz += c.mean_abs_dz_mm;
    mismatch += c.coverage_mismatch;
  }
  if (pictures) pictures->Commit();
  const double n = static_cast<double>(a.modules.size());
  const nlohmann::json out = {{"triangles", frame.triangles.size() + frame.ShaderTriangleCount()}, {"modules", rows}, {"mean_psnr_db", psnr / n},
                              {"mean_abs_dz_mm", dz / n}, {"mean_coverage_mismatch", mismatch / n},
                              {"mean_edge_offset_px", edge / n}};
  if (a.json) {
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  std::printf("%zu triangles; against the ray tracer over %zu modules: PSNR %.2f dB, mean |dz| %.3f mm, coverage mismatch %.3f%%, "
              "edges %.3f px off\n",
              out["triangles"].get<size_t>(), a.modules.size(), psnr / n, dz / n, 100 * mismatch / n, edge / n);
}

}  // namespace

void AddGlCommands(CLI::App& app) {
  CLI::App* gl = app.add_subcommand("gl", "Unmodified OpenGL programs: their calls intercepted and recorded");
  gl->require_subcommand(1);
  auto a = std::make_shared<RunArgs>();
  CLI::App* run = gl->add_subcommand("run", "Run an OpenGL program with liblfd_glwrap.so preloaded and record its frames");
  run->add_option("--out", a->out, "Output folder: stream.lfdgl (the command stream) and stream.json (a summary)");
  run->add_option("--stream", a->stream, "Live: publish each frame, self-contained, on this endpoint (stream \"gl\"; nodes: `lfd gl node`)");
  run->add_option("--frames", a->frames, "Frames to record, swap to swap")->check(CLI::Range(1, 100000))->capture_default_str();
  run->add_option("--seconds", a->seconds, "Give up after this long")->check(CLI::Range(0.1, 1e6))->capture_default_str();
  run->add_option("--display", a->display, "Re-render the last frame for every module of this display into OUT/modules (render-display's format)");
  run->add_option("--central-distance", a->central, "The program's eye-space distance that goes onto the screen (default: the centre of what it draws)");
  run->add_option("command", a->command, "-- PROGRAM ARGS…")->required();
  run->callback([a] { RunGl(*a); });

  AddGlNodeCommand(*gl);
  auto c = std::make_shared<CompareArgs>();
  CLI::App* compare = gl->add_subcommand("compare", "The back end's module images of a recorded frame against the ray tracer's of the same triangles");
  compare->add_option("FOLDER", c->folder, "A `lfd gl run --display` output folder (stream.lfdgl, modules/)")->required();
  compare->add_option("--display", c->display, "The display it was rendered for")->capture_default_str();
  compare->add_option("--modules", c->modules, "Modules to compare")->delimiter(',')->capture_default_str();
  compare->add_option("--drawn", c->drawn,
                      "For a shader program's frame: what it drew (JSON: model, projection, instances' eye_from_model, tint — "
                      "tests/gl_core_model_app writes it), ray-traced at the place the back end maps it to");
  compare->add_option("--out", c->out, "Also write each module's two images (back_end_NNN.png, ray_traced_NNN.png) here");
  compare->add_flag("--json", c->json, "Print JSON (modules[]: psnr_db, mean_abs_dz_mm, max_abs_dz_mm, coverage_mismatch; means)");
  compare->callback([c] { RunCompare(*c); });

  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* info = gl->add_subcommand("info", "What a recorded stream holds (checked as the back end reads it)");
  info->add_option("STREAM", *file, "A stream.lfdgl")->required();
  info->add_flag("--json", *json, "Print JSON (frames, vertices, display_lists, shader_draws, programs_linked, buffer_and_texture_bytes, ops, unsupported)");
  info->callback([file, json] {
    const nlohmann::json s = Summary(ReadGlStream(*file));
    if (*json) {
      std::printf("%s\n", s.dump(2).c_str());
      return;
    }
    std::printf("%s: %d frames, %lld vertices, %lld display lists, %lld shader draws, %lld programs linked, %lld bytes of buffers and textures\n",
                file->c_str(), s["frames"].get<int>(), static_cast<long long>(s["vertices"].get<int64_t>()),
                static_cast<long long>(s["display_lists"].get<int64_t>()), static_cast<long long>(s["shader_draws"].get<int64_t>()),
                static_cast<long long>(s["programs_linked"].get<int64_t>()), static_cast<long long>(s["buffer_and_texture_bytes"].get<int64_t>()));
  });
}

}  // namespace lfd::cli
