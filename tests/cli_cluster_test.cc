// `lfd frontend`, `lfd node` and `lfd cluster run` over the real binary (docs/cluster.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "tests/cli_fixture.h"

namespace {

using ::testing::HasSubstr;
using lfd::testing::Cli;
using lfd::testing::Result;
using lfd::testing::kTinyDisplay;
using lfd::testing::kTinyRig;

// The live system in one process: a front end and two nodes over ipc, every frame rendered.
TEST_F(Cli, ClusterRunRendersEveryFrameOnEveryNode) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const std::string cap = (dir_ / "cap").string();
  ASSERT_EQ(Run("scene render-rig --scene default --rig " + rig + " --frames 3 --on-observer-line " + display +
                " --out " + cap).code, 0);
  const Result r = Run("cluster run --display " + display + " --capture " + cap +
                       " --nodes 2 --count 12 --fps 40 --codec png --json --out " + (dir_ / "live").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["front_end"]["sent"], 12);
  EXPECT_EQ(j["lost"], 0);
  ASSERT_EQ(j["nodes"].size(), 2u);
  for (const auto& n : j["nodes"]) {
    EXPECT_EQ(n["rendered"], 12);
    EXPECT_EQ(n["rejected"], 0);
    EXPECT_FALSE(n["latency"]["median_ms"].is_null());
  }
  EXPECT_TRUE(std::filesystem::exists(dir_ / "live" / "node_1" / "module_002.png"));
  // A bad endpoint is named, exit 1.
  const Result bad = Run("frontend --capture " + cap + " --endpoint carrier-pigeon://roof");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("carrier-pigeon://roof"));
}

}  // namespace
