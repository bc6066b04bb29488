#pragma once

// A component's contract, declared in one static function: its ports, its
// parameters and when it runs. Graph validation, `tipflow plugins` and the
// docs are all produced from this declaration.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tipflow/framework/messages.hpp"

namespace tipflow {

enum class ParamType { Bool, Int, Double, String, DoubleList };
using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;

std::string_view to_string(ParamType t);
std::string format_value(const ParamValue& v);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  ParamValue default_value;
  std::string doc;
  std::optional<double> min, max;     // for Int and Double
  std::vector<std::string> choices;   // for String; empty = free text

  ParamSpec& range(double lo, double hi) { min = lo; max = hi; return *this; }
  ParamSpec& at_least(double lo) { min = lo; return *this; }
  ParamSpec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
};

struct PortSpec {
  std::string name;
  std::string type;          // MessageTraits<T>::name
  int type_version = 0;
  std::string doc;
  bool is_input = true;
  bool required = true;      // inputs: must be connected
  bool trigger = true;       // inputs: an arrival runs the component
  std::string sync_group;    // inputs: paired by timestamp with the group's other ports
  std::int64_t sync_tolerance_ns = 0;

  // An input that need not be connected.
  PortSpec& optional() { required = false; return *this; }
  // An input whose latest value is read when the component runs, without
  // running it on arrival (a target, an estimate, a latched setting).
  PortSpec& latched() { trigger = false; return *this; }
  // Inputs of one group are delivered together, matched by stamp.
  PortSpec& sync(std::string group, double tolerance_s = 0.0);
};

class Spec {
 public:
  Spec& doc(std::string text) { doc_ = std::move(text); return *this; }

  template <Message T>
  PortSpec& input(std::string name, std::string doc) {
    return add_port<T>(std::move(name), std::move(doc), true);
  }
  template <Message T>
  PortSpec& output(std::string name, std::string doc) {
    return add_port<T>(std::move(name), std::move(doc), false);
  }

  ParamSpec& param(std::string name, bool def, std::string doc) { return add_param(std::move(name), ParamType::Bool, def, std::move(doc)); }
  ParamSpec& param(std::string name, int def, std::string doc) { return add_param(std::move(name), ParamType::Int, std::int64_t{def}, std::move(doc)); }
  ParamSpec& param(std::string name, double def, std::string doc) { return add_param(std::move(name), ParamType::Double, def, std::move(doc)); }
  ParamSpec& param(std::string name, const char* def, std::string doc) { return add_param(std::move(name), ParamType::String, std::string(def), std::move(doc)); }
  ParamSpec& param(std::string name, std::string def, std::string doc) { return add_param(std::move(name), ParamType::String, std::move(def), std::move(doc)); }
  ParamSpec& param(std::string name, std::vector<double> def, std::string doc) { return add_param(std::move(name), ParamType::DoubleList, std::move(def), std::move(doc)); }

  // The component also runs periodically, at the rate (Hz) held by the named
  // Double parameter: sources such as cameras and the HAL.
  Spec& timer(std::string rate_param) { timer_param_ = std::move(rate_param); return *this; }

  const std::string& description() const { return doc_; }
  const std::deque<PortSpec>& ports() const { return ports_; }
  const std::deque<ParamSpec>& params() const { return params_; }
  const std::string& timer_param() const { return timer_param_; }
  const PortSpec* port(std::string_view name) const;
  const ParamSpec* param_spec(std::string_view name) const;

 private:
  template <Message T>
  PortSpec& add_port(std::string name, std::string doc, bool is_input) {
    PortSpec p;
    p.name = std::move(name);
    p.type = std::string(MessageTraits<T>::name);
    p.type_version = MessageTraits<T>::version;
    p.doc = std::move(doc);
    p.is_input = is_input;
    p.required = is_input;
    return ports_.emplace_back(std::move(p));
  }
  ParamSpec& add_param(std::string name, ParamType type, ParamValue def, std::string doc);

  std::string doc_;
  std::deque<PortSpec> ports_;
  std::deque<ParamSpec> params_;
  std::string timer_param_;
};

}  // namespace tipflow
