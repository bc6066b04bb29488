// A plugin that needs a function nobody defines: dlopen(RTLD_NOW) must fail.
#include "tipflow/framework/component.hpp"

extern "C" int tipflow_test_function_that_does_not_exist(int);

namespace {
struct NeedsSymbol : tipflow::Component {
  static void declare(tipflow::Spec& s) { s.doc("never loads"); }
  void process(tipflow::Context&) override { tipflow_test_function_that_does_not_exist(1); }
};
}  // namespace
TIPFLOW_COMPONENT(NeedsSymbol, "needs_symbol")
