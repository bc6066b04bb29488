// A plugin linked against a library that is not on the loader's path.
#include "tipflow/framework/component.hpp"

int tipflow_test_dep_value();

namespace {
struct NeedsDep : tipflow::Component {
  static void declare(tipflow::Spec& s) { s.doc("never loads"); }
  void process(tipflow::Context&) override { (void)tipflow_test_dep_value(); }
};
}  // namespace
TIPFLOW_COMPONENT(NeedsDep, "needs_dep")
