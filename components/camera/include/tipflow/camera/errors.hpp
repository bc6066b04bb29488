#pragma once

#include <stdexcept>
#include <string>

namespace tipflow::camera {

// Every bad input to the renderer (unknown tool, missing video, bad config or
// pose) is reported with this type and a message naming what is wrong.
class RenderError : public std::runtime_error {
public:
  explicit RenderError(const std::string& what) : std::runtime_error("tipflow::camera: " + what) {}
};

}  // namespace tipflow::camera
