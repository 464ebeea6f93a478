// SPDX-License-Identifier: LGPL-2.1-or-later
// Error type of libmiketalk: every failure a user can fix is reported as a
// miketalk::Error whose message says what is wrong and how to fix it, and whose
// where() names the file, field or value at fault (DESIGN.md, Errors).
#pragma once

#include <stdexcept>
#include <string>

namespace miketalk {

class Error : public std::runtime_error {
 public:
  // what_is_wrong: a sentence for the user (what failed and what to do about it).
  // where: the file, path or value at fault; may be empty.
  explicit Error(const std::string& what_is_wrong, std::string where = {});

  const std::string& where() const noexcept { return where_; }

  // "<where>: <what>" or just "<what>"; what tools print.
  std::string describe() const;

 private:
  std::string where_;
};

}  // namespace miketalk
