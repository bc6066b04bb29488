#pragma once

// The resolved parameter values of one component instance: every declared
// parameter is present, type-checked and range-checked before configure().
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

#include "tipflow/framework/spec.hpp"

namespace tipflow {

class Params {
 public:
  template <class T>
  T get(std::string_view name) const {
    const ParamValue& v = value(name);
    if constexpr (std::is_same_v<T, bool>) {
      return checked<bool>(v, name);
    } else if constexpr (std::is_integral_v<T>) {
      return static_cast<T>(checked<std::int64_t>(v, name));
    } else if constexpr (std::is_floating_point_v<T>) {
      return static_cast<T>(checked<double>(v, name));
    } else {
      return checked<T>(v, name);
    }
  }

  const ParamValue& value(std::string_view name) const;
  bool contains(std::string_view name) const { return values_.find(name) != values_.end(); }
  void set(std::string name, ParamValue v) { values_[std::move(name)] = std::move(v); }
  const std::map<std::string, ParamValue, std::less<>>& all() const { return values_; }

 private:
  template <class T>
  static const T& checked(const ParamValue& v, std::string_view name) {
    if (const T* p = std::get_if<T>(&v)) return *p;
    throw std::logic_error("parameter '" + std::string(name) + "' read with the wrong type");
  }

  std::map<std::string, ParamValue, std::less<>> values_;
};

}  // namespace tipflow
