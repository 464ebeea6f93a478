// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <chrono>

namespace miketalk::floweval {

class Timer {
 public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  double ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace miketalk::floweval
