#pragma once

// The component types known to this process: those registered by the plugin
// libraries found on the search path, each with its declared Spec.
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tipflow/framework/component.hpp"

namespace tipflow {

struct ComponentType {
  std::string name;
  Spec spec;
  std::string library;  // the file it came from; "(built-in)" for tests
  const detail::ComponentRegistration* reg = nullptr;
};

// Something wrong with a plugin library, found while loading it. Loading goes
// on; the problem is reported by `tipflow plugins` and, if a graph needs a
// type that the library should have offered, by graph validation.
struct PluginProblem {
  std::string library;
  std::string message;
};

struct ComponentDeleter {
  void (*destroy)(Component*) = nullptr;
  void operator()(Component* c) const { if (c && destroy) destroy(c); }
};
using ComponentPtr = std::unique_ptr<Component, ComponentDeleter>;

class Registry {
 public:
  // The registry that plugin libraries register into while they load.
  static Registry& global();

  // The plugin directories in search order: each entry of TIPFLOW_PLUGIN_PATH
  // (colon-separated), then lib/tipflow beside the running executable (the
  // build tree and an installed tree look alike), then the install prefix.
  static std::vector<std::filesystem::path> default_search_path();

  // Loads every shared library in the directories (non-recursive). A file
  // name already loaded from an earlier directory is shadowed, as on PATH.
  void load_plugins(const std::vector<std::filesystem::path>& dirs);
  // Loads one library; returns false (and records a problem) on failure.
  bool load_library(const std::filesystem::path& file);

  void add(const detail::ComponentRegistration& reg, std::string library);

  const ComponentType* find(std::string_view type) const;
  std::vector<std::string> closest(std::string_view type, std::size_t n = 3) const;
  std::vector<const ComponentType*> types() const;
  const std::vector<PluginProblem>& problems() const { return problems_; }
  const std::vector<std::filesystem::path>& libraries() const { return libraries_; }

  ComponentPtr create(const ComponentType& type) const;

 private:
  void on_register(const detail::ComponentRegistration* reg);

  std::map<std::string, ComponentType, std::less<>> types_;
  std::vector<PluginProblem> problems_;
  std::vector<std::filesystem::path> libraries_;
  std::vector<std::string> loaded_names_;
  std::string loading_;  // library being registered, for attribution
};

// Edit distance, for "did you mean" hints.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace tipflow
