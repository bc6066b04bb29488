#include <catch2/catch.hpp>
#include <fstream>
#include <iterator>

#include "tipflow/transport/config.hpp"
#include "tipflow/transport/dds_bridge.hpp"

using namespace tipflow;
using namespace tipflow::transport;

namespace {
GraphDecl graph_with(const std::string& transport) {
  GraphDecl g;
  g.file = "g.yaml";
  g.name = "g";
  g.transport = YAML::Load(transport);
  return g;
}
}  // namespace

TEST_CASE("the transport section defaults to loopback discovery on domain 0") {
  unsetenv("TIPFLOW_DDS_DOMAIN");
  const auto c = parse_transport(graph_with("{}"));
  CHECK(c.discovery == Discovery::Local);
  CHECK(c.domain == 0);
  CHECK(c.data_sharing);
}

TEST_CASE("transport errors name the file and line") {
  unsetenv("TIPFLOW_DDS_DOMAIN");
  try {
    parse_transport(graph_with("domain: 7\ndiscovery: carrier_pigeon\nhosts: {a: 300.1.1.1}\nbogus: 1\n"));
    FAIL("accepted a bad transport section");
  } catch (const GraphError& e) {
    const auto& d = e.diagnostics();
    REQUIRE(d.size() == 3);
    std::string all;
    for (const auto& x : d) all += to_string(x.where) + ": " + x.message + "\n";
    CHECK(all.find("g.yaml:4") != std::string::npos);
    CHECK(all.find("unknown key 'bogus'") != std::string::npos);
    CHECK(all.find("g.yaml:2") != std::string::npos);
    CHECK(all.find("carrier_pigeon") != std::string::npos);
    CHECK(all.find("'300.1.1.1' is not an IPv4 address") != std::string::npos);
  }
}

TEST_CASE("initial peers discovery needs its peers, and the env overrides the domain") {
  unsetenv("TIPFLOW_DDS_DOMAIN");
  CHECK_THROWS_AS(parse_transport(graph_with("discovery: initial_peers\n")), GraphError);
  setenv("TIPFLOW_DDS_DOMAIN", "42", 1);
  const auto c = parse_transport(graph_with("discovery: initial_peers\ninitial_peers: [198.18.0.1]\n"));
  CHECK(c.domain == 42);
  CHECK(c.initial_peers == std::vector<std::string>{"198.18.0.1"});
  setenv("TIPFLOW_DDS_DOMAIN", "x", 1);
  CHECK_THROWS_AS(parse_transport(graph_with("{}")), GraphError);
  unsetenv("TIPFLOW_DDS_DOMAIN");
}

TEST_CASE("wire type names carry the message version and the framework version") {
  CHECK(wire_type_name("tipflow/Image") == "tipflow::msg::Image@v1@tipflow-" + std::string(kFrameworkVersion));
  CHECK(wire_type_name("tipflow/Image", "0.0.9") != wire_type_name("tipflow/Image"));
}

TEST_CASE("every message type has DDS type support (its version is known to the bridge)") {
  const std::string_view names[] = {MessageTraits<msg::Image>::name,       MessageTraits<msg::EdgeSet>::name,
                                    MessageTraits<msg::TipDetection>::name, MessageTraits<msg::HandPose>::name,
                                    MessageTraits<msg::JointState>::name,   MessageTraits<msg::JointCommand>::name,
                                    MessageTraits<msg::TipEstimate>::name,  MessageTraits<msg::ImageTarget>::name,
                                    MessageTraits<msg::GroundTruth>::name};
  for (const auto name : names) {
    INFO(name);
    CHECK(wire_type_name(name).find("@v1@") != std::string::npos);
  }
  CHECK(wire_type_name("tipflow/NoSuchType").find("@v0@") != std::string::npos);
}

TEST_CASE("every key of the transport section is documented in docs/distributed.md") {
  std::ifstream f(std::string(TIPFLOW_SOURCE_DIR) + "/docs/distributed.md");
  const std::string doc((std::istreambuf_iterator<char>(f)), {});
  REQUIRE_FALSE(doc.empty());
  for (const auto& key : transport_keys()) {
    INFO(key);
    CHECK(doc.find("`" + key + "`") != std::string::npos);
  }
}
