#include "tipflow/framework/registry.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <mutex>
#include <system_error>

namespace fs = std::filesystem;

#ifndef TIPFLOW_INSTALL_PLUGIN_DIR
#define TIPFLOW_INSTALL_PLUGIN_DIR "/usr/local/lib/tipflow"
#endif

namespace tipflow {
namespace {
// Registrations made by the static registrars of the library being loaded.
// A library's initialisers run once per process, so what they registered is
// kept per file and replayed when another Registry loads the same file.
thread_local std::vector<const detail::ComponentRegistration*>* g_capture = nullptr;
std::mutex g_cache_m;
std::map<std::string, std::vector<const detail::ComponentRegistration*>> g_cache;
}  // namespace
}  // namespace tipflow

extern "C" void tipflow_register_component_v1(const tipflow::detail::ComponentRegistration* reg) {
  if (tipflow::g_capture) tipflow::g_capture->push_back(reg);
  else tipflow::Registry::global().add(*reg, "(linked in)");
}

namespace tipflow {

Registry& Registry::global() {
  static Registry r;
  return r;
}

static fs::path executable_dir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::vector<fs::path> Registry::default_search_path() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("TIPFLOW_PLUGIN_PATH")) {
    std::string s = env;
    std::size_t start = 0;
    while (start <= s.size()) {
      std::size_t end = s.find(':', start);
      if (end == std::string::npos) end = s.size();
      if (end > start) dirs.emplace_back(s.substr(start, end - start));
      start = end + 1;
    }
  }
  if (fs::path exe = executable_dir(); !exe.empty()) dirs.push_back(exe.parent_path() / "lib" / "tipflow");
  dirs.emplace_back(TIPFLOW_INSTALL_PLUGIN_DIR);
  return dirs;
}

void Registry::load_plugins(const std::vector<fs::path>& dirs) {
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".so") files.push_back(e.path());
    std::sort(files.begin(), files.end());  // a fixed load order
    for (const auto& f : files) {
      const std::string name = f.filename().string();
      if (std::find(loaded_names_.begin(), loaded_names_.end(), name) != loaded_names_.end()) continue;
      loaded_names_.push_back(name);
      load_library(f);
    }
  }
}

bool Registry::load_library(const fs::path& file) {
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(file, ec);
  const std::string key = ec ? file.string() : canon.string();
  std::vector<const detail::ComponentRegistration*> regs;
  {
    std::lock_guard lk(g_cache_m);
    auto it = g_cache.find(key);
    if (it != g_cache.end()) {
      regs = it->second;
    } else {
      g_capture = &regs;
      // RTLD_NOW: a missing symbol is reported here, not as a crash mid-run.
      // Libraries stay loaded for the process's lifetime: component code and
      // message deleters may still be referenced by shared messages.
      void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
      g_capture = nullptr;
      if (!handle) {
        const char* err = dlerror();
        problems_.push_back({file.string(), std::string("cannot be loaded: ") + (err ? err : "unknown dlopen error")});
        return false;
      }
      g_cache[key] = regs;
    }
  }
  libraries_.push_back(file);
  if (regs.empty())
    problems_.push_back({file.string(), "registers no component (is it a tipflow plugin? use TIPFLOW_COMPONENT)"});
  loading_ = file.string();
  for (const auto* r : regs) on_register(r);
  loading_.clear();
  return true;
}

void Registry::add(const detail::ComponentRegistration& reg, std::string library) {
  loading_ = std::move(library);
  on_register(&reg);
  loading_.clear();
}

void Registry::on_register(const detail::ComponentRegistration* reg) {
  const std::string lib = loading_.empty() ? std::string("(linked in)") : loading_;
  if (reg->abi_version != kAbiVersion) {
    problems_.push_back({lib, std::string("was built against tipflow ") + reg->framework_version + " (ABI " +
                                  std::to_string(reg->abi_version) + "), but this runtime is tipflow " +
                                  kFrameworkVersion + " (ABI " + std::to_string(kAbiVersion) +
                                  "); rebuild the plugin against this framework"});
    return;
  }
  const std::string name = reg->type_name;
  if (auto it = types_.find(name); it != types_.end()) {
    problems_.push_back({lib, "offers component type '" + name + "', which " + it->second.library +
                                  " already offers; keeping the first (remove one of the two libraries)"});
    return;
  }
  ComponentType t;
  t.name = name;
  t.library = lib;
  t.reg = reg;
  reg->declare(t.spec);
  types_.emplace(name, std::move(t));
}

const ComponentType* Registry::find(std::string_view type) const {
  auto it = types_.find(type);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<const ComponentType*> Registry::types() const {
  std::vector<const ComponentType*> out;
  for (const auto& [n, t] : types_) out.push_back(&t);
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::vector<std::string> Registry::closest(std::string_view type, std::size_t n) const {
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& [name, t] : types_) {
    std::size_t d = edit_distance(type, name);
    if (name.find(type) != std::string::npos || std::string_view(type).find(name) != std::string_view::npos)
      d = std::min<std::size_t>(d, 1);
    if (d <= std::max<std::size_t>(3, type.size() / 2)) scored.emplace_back(d, name);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < scored.size() && i < n; ++i) out.push_back(scored[i].second);
  return out;
}

ComponentPtr Registry::create(const ComponentType& type) const {
  return ComponentPtr(type.reg->create(), ComponentDeleter{type.reg->destroy});
}

}  // namespace tipflow
