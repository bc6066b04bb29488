#pragma once

#include <stdexcept>
#include <string>

namespace tipflow::hal {

// Every failure of this package (bad robot files, bad HAL usage) is a HalError
// whose message names the file / joint / key that is wrong.
class HalError : public std::runtime_error {
public:
    explicit HalError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace tipflow::hal
