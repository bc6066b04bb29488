// Built twice into two libraries: both offer the type 'duplicate_type'.
#include "tipflow/framework/component.hpp"

namespace {
struct Dup : tipflow::Component {
  static void declare(tipflow::Spec& s) { s.doc("offered twice"); }
  void process(tipflow::Context&) override {}
};
}  // namespace
TIPFLOW_COMPONENT(Dup, "duplicate_type")
