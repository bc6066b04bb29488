#include <catch2/catch.hpp>
#include <fstream>
#include <iterator>

#include "tipflow/framework/registry.hpp"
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

TEST_CASE("the transport's switches are true or false, and an error names the key and line") {
  unsetenv("TIPFLOW_DDS_DOMAIN");
  const auto c = parse_transport(graph_with("data_sharing: false\nread_in_place: no\n"));
  CHECK_FALSE(c.data_sharing);
  CHECK_FALSE(c.read_in_place);
  CHECK(parse_transport(graph_with("domain: 1\n")).read_in_place);
  try {
    parse_transport(graph_with("data_sharing: maybe\nread_in_place: [1]\n"));
    FAIL("accepted switches that are not true or false");
  } catch (const GraphError& e) {
    std::string all;
    for (const auto& x : e.diagnostics()) all += to_string(x.where) + ": " + x.message + "\n";
    CHECK(e.diagnostics().size() == 2);
    CHECK(all.find("g.yaml:1:15: 'transport.data_sharing' must be true or false") != std::string::npos);
    CHECK(all.find("g.yaml:2:16: 'transport.read_in_place' must be true or false") != std::string::npos);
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

namespace {
// The graph's processes: cam (host `cam_host`) publishes images to near
// (host `near_host`) and far (host `far_host`), and detections to far.
ResolvedGraph wire_graph(const Registry& r, const std::string& cam_host, const std::string& near_host,
                         const std::string& far_host, const std::string& transport) {
  const auto on = [](const std::string& h) { return h.empty() ? std::string("{}") : "{host: " + h + "}"; };
  const std::string yaml = "name: w\ncomponents:\n"
                           "  cam: {type: image_source, process: cam}\n"
                           "  dets: {type: counter_source, process: cam}\n"
                           "  near: {type: image_check, process: near}\n"
                           "  far: {type: image_check, process: far}\n"
                           "  rec: {type: recorder, process: far}\n"
                           "connections:\n"
                           "  - cam.image -> near.image\n"
                           "  - cam.image -> far.image\n"
                           "  - dets.out -> rec.in\n"
                           "processes: {cam: " + on(cam_host) + ", near: " + on(near_host) + ", far: " + on(far_host) +
                           "}\ntransport: " + transport + "\n";
  return resolve_graph(parse_graph(yaml, "w.yaml"), r);
}
}  // namespace

TEST_CASE("the graph decides each edge's wire form: images between hosts or without data-sharing go compact") {
  unsetenv("TIPFLOW_DDS_DOMAIN");
  Registry r;
  r.load_plugins({std::string(TIPFLOW_BINARY_DIR) + "/tests/plugins/good"});
  const std::string two_hosts =
      "{discovery: initial_peers, hosts: {alpha: 198.18.0.1, beta: 198.18.0.2}, initial_peers: [198.18.0.1, 198.18.0.2]";
  const std::string native = wire_type_name("tipflow/Image");
  const std::string compact = wire_type_name("tipflow/Image", nullptr, WireForm::Compact);
  CHECK(compact == "tipflow::msg::CompactImage@v1@tipflow-" + std::string(kFrameworkVersion));

  SECTION("one output read on its own host and on another: two topics, each side's best") {
    const auto g = wire_graph(r, "alpha", "alpha", "beta", two_hosts + "}");
    const auto cfg = parse_transport(g.decl);
    const auto to_near = edge_wire(g, cfg, g.decl.connections[0]);
    const auto to_far = edge_wire(g, cfg, g.decl.connections[1]);
    const auto dets = edge_wire(g, cfg, g.decl.connections[2]);
    CHECK_FALSE(to_near.crosses_hosts);
    CHECK(to_near.form == WireForm::Native);
    CHECK(to_near.topic == "tipflow/w/cam/image");
    CHECK(to_near.type_name == native);
    CHECK(to_far.crosses_hosts);
    CHECK(to_far.form == WireForm::Compact);
    CHECK(to_far.topic == "tipflow/w/cam/image/compact");
    CHECK(to_far.type_name == compact);
    // Only images have a compact form.
    CHECK(dets.crosses_hosts);
    CHECK(dets.form == WireForm::Native);
    CHECK(dets.topic == "tipflow/w/dets/out");
  }
  SECTION("data-sharing off: the plain type would be copied whole even on one host") {
    const auto g = wire_graph(r, "", "", "", "{data_sharing: false}");
    const auto w = edge_wire(g, parse_transport(g.decl), g.decl.connections[0]);
    CHECK_FALSE(w.crosses_hosts);
    CHECK(w.form == WireForm::Compact);
  }
  SECTION("by default, and for processes without a host, every process is on this machine") {
    for (const auto& g : {wire_graph(r, "", "", "", "{}"), wire_graph(r, "alpha", "", "", two_hosts + "}")}) {
      const auto cfg = parse_transport(g.decl);
      for (const auto& e : g.decl.connections) {
        const auto w = edge_wire(g, cfg, e);
        CHECK_FALSE(w.crosses_hosts);
        CHECK(w.form == WireForm::Native);
      }
    }
  }
  CHECK_THROWS_AS(wire_type_name("tipflow/TipDetection", nullptr, WireForm::Compact), TransportError);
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
