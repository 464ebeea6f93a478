// SPDX-License-Identifier: LGPL-2.1-or-later
#include "common/error.h"

#include <utility>

namespace miketalk {

Error::Error(const std::string& what_is_wrong, std::string where)
    : std::runtime_error(what_is_wrong), where_(std::move(where)) {}

std::string Error::describe() const {
  if (where_.empty()) return what();
  return where_ + ": " + what();
}

}  // namespace miketalk
