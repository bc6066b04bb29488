#include "tipflow/transport/lockstep.hpp"

#include <atomic>
#include <stdexcept>

#include "message_list.hpp"

namespace tipflow::transport {
namespace {

std::atomic<DdsBridge*> g_bridge{nullptr};

template <Message T>
class Receiver : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Feeds a remote topic into this process in lock-step: each tick publishes the next message once it has "
          "arrived, and ends when the writing process has finished (injected by the DDS transport).");
    s.output<T>("out", "the remote topic's messages, in order, none lost");
    s.param("topic", "", "the DDS topic it takes from");
    s.param("rate_hz", 1000.0, "ticks per second of simulated time: the process clock advances 1/rate per message")
        .range(1e-3, 1e9);
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    topic_ = p.get<std::string>("topic");
    if (topic_.empty()) throw std::runtime_error("parameter 'topic' must name a DDS topic");
    if (!g_bridge.load()) throw std::runtime_error("no DDS bridge is running: receivers exist only in lock-step runs");
  }
  void process(Context& ctx) override {
    auto m = g_bridge.load()->take_next(topic_);
    if (!m) return ctx.end_of_stream();
    ctx.publish<T>("out", std::static_pointer_cast<const T>(m->ptr));
  }

 private:
  std::string topic_;
};

template <Message T>
void add_receiver(Registry& r) {
  static const std::string name = "dds_rx:" + std::string(MessageTraits<T>::name);
  static const detail::ComponentRegistration reg{
      TIPFLOW_ABI_VERSION, TIPFLOW_FRAMEWORK_VERSION, name.c_str(), __FILE__,
      [](Spec& s) { Receiver<T>::declare(s); }, []() -> Component* { return new Receiver<T>(); },
      [](Component* c) { delete c; }};
  if (!r.find(name)) r.add(reg, "(built-in: tipflow_dds)");
}

std::string port_type(const ResolvedGraph& g, const Endpoint& e) {
  for (const auto& p : g.find(e.component)->type->spec.ports())
    if (p.name == e.port) return p.type;
  throw TransportError("no port '" + e.str() + "'");
}

}  // namespace

void register_receivers(Registry& r) {
#define TIPFLOW_DDS_RECEIVER(Type) add_receiver<msg::Type>(r);
  TIPFLOW_DDS_MESSAGES(TIPFLOW_DDS_RECEIVER)
#undef TIPFLOW_DDS_RECEIVER
}

GraphDecl lockstep_graph(const ResolvedGraph& g, const std::string& process) {
  GraphDecl out = g.decl;
  out.connections.clear();
  const TransportConfig config = parse_transport(g.decl);
  std::map<std::string, std::string> receiver_of;  // topic -> receiver component
  for (const auto& e : g.decl.connections) {
    const auto* from = g.find(e.from.component);
    const auto* to = g.find(e.to.component);
    if (process_of(*to->decl) != process || process_of(*from->decl) == process) {
      out.connections.push_back(e);
      continue;
    }
    const std::string topic = edge_wire(g, config, e).topic;
    auto [it, fresh] = receiver_of.try_emplace(topic, "dds_rx__" + e.from.component + "__" + e.from.port);
    if (fresh) {
      ComponentDecl rx;
      rx.name = it->second;
      rx.type = "dds_rx:" + port_type(g, e.from);
      rx.process = process;
      rx.params["topic"] = ParamDecl{YAML::Node(topic), e.where, false};
      rx.where = rx.type_where = e.where;
      out.components.push_back(std::move(rx));
    }
    ConnectionDecl c = e;
    c.from = {it->second, "out"};
    out.connections.push_back(c);
  }
  return out;
}

void set_lockstep_bridge(DdsBridge* bridge) { g_bridge.store(bridge); }

}  // namespace tipflow::transport
