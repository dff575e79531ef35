#pragma once
// The fixture of the end-to-end tests: runs the real `lfd` binary and returns its exit code
// (0 ok, 1 failure, 2 bad usage), stdout and stderr.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "lfd/util/testing.h"

namespace lfd::testing {

struct Result {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

class Cli : public TempDirTest {
 protected:
  Result Run(const std::string& args) {
    const std::string err_file = (dir_ / "stderr.txt").string();
    const std::string command = std::string(LFD_BINARY) + " " + args + " 2>" + err_file;
    Result r;
    FILE* pipe = popen(command.c_str(), "r");
    EXPECT_NE(pipe, nullptr);
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
    const int status = pclose(pipe);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(err_file);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
    return r;
  }

  std::string WriteFile(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
};

// A display and a rig small enough for a test to render and convert in well under a second.
inline const char* kTinyDisplay = R"({"name": "tiny", "screen": {"width_mm": 160, "height_mm": 90},
  "modules": {"generate": {"count": 8, "resolution": [64, 36], "fov_deg": 40, "angular_resolution_deg": 2}},
  "observer": {"distance_mm": 400}, "nodes": {"modules_per_node": 2}})";
inline const char* kTinyRig = R"({"name": "tiny", "generate": {"layout": "linear", "count": 3, "baseline": 0.3,
  "distance": 1.0, "resolution": [64, 48], "fov_deg": 50}})";

}  // namespace lfd::testing
