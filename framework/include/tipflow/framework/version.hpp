#pragma once

// The framework's identity. A plugin records the values it was compiled
// against; the runtime refuses a plugin whose ABI differs from its own.
#define TIPFLOW_FRAMEWORK_VERSION "0.2.0"
#define TIPFLOW_ABI_VERSION 1

namespace tipflow {
inline constexpr const char* kFrameworkVersion = TIPFLOW_FRAMEWORK_VERSION;
inline constexpr int kAbiVersion = TIPFLOW_ABI_VERSION;
}  // namespace tipflow
