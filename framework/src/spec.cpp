#include "tipflow/framework/spec.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tipflow/framework/component.hpp"
#include "tipflow/framework/params.hpp"

namespace tipflow {

std::string_view to_string(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
    case ParamType::DoubleList: return "list of double";
  }
  return "?";
}

std::string format_value(const ParamValue& v) {
  std::ostringstream os;
  os.precision(15);
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) {
          os << (x ? "true" : "false");
        } else if constexpr (std::is_same_v<T, std::string>) {
          os << '"' << x << '"';
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          os << '[';
          for (std::size_t i = 0; i < x.size(); ++i) os << (i ? ", " : "") << x[i];
          os << ']';
        } else {
          os << x;
        }
      },
      v);
  return os.str();
}

PortSpec& PortSpec::sync(std::string group, double tolerance_s) {
  sync_group = std::move(group);
  sync_tolerance_ns = from_seconds(tolerance_s);
  return *this;
}

const PortSpec* Spec::port(std::string_view name) const {
  for (const auto& p : ports_)
    if (p.name == name) return &p;
  return nullptr;
}

const ParamSpec* Spec::param_spec(std::string_view name) const {
  for (const auto& p : params_)
    if (p.name == name) return &p;
  return nullptr;
}

ParamSpec& Spec::add_param(std::string name, ParamType type, ParamValue def, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = type;
  p.default_value = std::move(def);
  p.doc = std::move(doc);
  return params_.emplace_back(std::move(p));
}

const ParamValue& Params::value(std::string_view name) const {
  auto it = values_.find(name);
  if (it == values_.end())
    throw std::logic_error("parameter '" + std::string(name) + "' is not declared by this component");
  return it->second;
}

void Context::type_error(std::string_view port, std::string_view want, std::string_view got) const {
  throw std::logic_error("component '" + name() + "' read port '" + std::string(port) + "' as " +
                         std::string(want) + " but it carries " + std::string(got));
}

void Context::empty_loan_error(std::string_view port) const {
  throw std::logic_error("component '" + name() + "' published on port '" + std::string(port) +
                         "' a loan that was already published or moved from");
}

}  // namespace tipflow
