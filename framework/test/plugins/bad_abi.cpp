// A plugin that claims another framework ABI: the runtime must refuse it.
#include "tipflow/framework/component.hpp"

namespace {
struct Nothing : tipflow::Component {
  static void declare(tipflow::Spec&) {}
  void process(tipflow::Context&) override {}
};
const tipflow::detail::ComponentRegistration reg{
    TIPFLOW_ABI_VERSION + 41, "9.9.9", "future_component", __FILE__,
    [](tipflow::Spec& s) { Nothing::declare(s); },
    []() -> tipflow::Component* { return new Nothing(); },
    [](tipflow::Component* c) { delete c; }};
const int registered = (tipflow_register_component_v1(&reg), 0);
}  // namespace
