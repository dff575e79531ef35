#include "lfd/cluster/control_channel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include <zmq.hpp>

#include "lfd/util/error.h"

namespace lfd {
namespace {

using std::chrono::milliseconds;

TEST(ControlChannel, NodesFetchTheConfigurationAndBadRequestsDoNotStopTheServer) {
  const std::string endpoint =
      "ipc://" + (std::filesystem::temp_directory_path() / ("lfd-control-" + std::to_string(::getpid()))).string();
  const nlohmann::json configuration = {{"display", {{"name", "tiny"}}}, {"rig", {{"name", "r"}}}};
  ControlServer server(endpoint, configuration);
  std::atomic<bool> done{false};
  std::thread serving([&] {
    while (!done) server.Serve(milliseconds(20));
  });
  EXPECT_EQ(ControlRequest(endpoint, {{"type", "config"}}, milliseconds(2000))["configuration"], configuration);
  // Garbage, a wrong type, a health report without a node: each refused by name, the server goes on.
  {
    zmq::context_t ctx(1);
    zmq::socket_t raw(ctx, zmq::socket_type::req);
    raw.set(zmq::sockopt::linger, 0);
    raw.connect(endpoint);
    raw.send(zmq::str_buffer("{not json"), zmq::send_flags::none);
    zmq::message_t reply;
    ASSERT_TRUE(raw.recv(reply, zmq::recv_flags::none));
    const auto j = nlohmann::json::parse(reply.to_string_view());
    EXPECT_FALSE(j["ok"].get<bool>());
  }
  for (const nlohmann::json& bad : {nlohmann::json{{"type", "reboot"}}, nlohmann::json{{"type", "health"}},
                                    nlohmann::json::array({1, 2})}) {
    try {
      ControlRequest(endpoint, bad, milliseconds(2000));
      ADD_FAILURE() << bad.dump() << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("control"), std::string::npos) << e.what();
    }
  }
  ControlRequest(endpoint, {{"type", "health"}, {"node", 3}, {"rendered", 42}}, milliseconds(2000));
  EXPECT_EQ(ControlRequest(endpoint, {{"type", "config"}}, milliseconds(2000))["configuration"], configuration);
  done = true;
  serving.join();
  EXPECT_EQ(server.refused(), 4u);
  ASSERT_EQ(server.health().count(3), 1u);
  EXPECT_EQ(server.health().at(3)["rendered"], 42);
}

TEST(ControlChannel, NoServerIsATimeoutNamingTheEndpoint) {
  try {
    ControlRequest("ipc:///tmp/lfd-nobody-" + std::to_string(::getpid()), {{"type", "config"}}, milliseconds(200));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no reply within 200 ms"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lfd
