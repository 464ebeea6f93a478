// SPDX-License-Identifier: LGPL-2.1-or-later
// Phone -> viseme map (paper section 4). Loaded from a GKeyFile data file
// (data/phonemaps/*.phonemap) and validated like any other input.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace miketalk {

class PhoneMap {
 public:
  // Throws miketalk::Error naming the file and the problem.
  static PhoneMap load(const std::string& path);
  // `source` names the text in error messages (a path, or "<string>").
  static PhoneMap parse(const std::string& text, const std::string& source);

  const std::string& phoneSet() const { return phone_set_; }
  // The viseme names, in the map's order; a viseme's index is its position.
  const std::vector<std::string>& visemes() const { return visemes_; }
  int visemeIndex(const std::string& name) const;  // -1 when not a viseme of this map
  int silenceViseme() const { return silence_; }

  // Viseme targets of a phone: one, or two for a diphthong (first half,
  // second half). nullptr when the phone is not in the map.
  const std::vector<int>* targets(const std::string& phone) const;

  // The phones of `phone_set` this map does not map (empty when it covers them).
  std::vector<std::string> unmappedPhones(const std::vector<std::string>& phone_set) const;

  // The visemes the map uses that `available` lacks (empty when covered).
  std::vector<std::string> missingVisemes(const std::vector<std::string>& available) const;

  // Every phone of Festival's radio phone set (radio_phones.scm), silences included.
  static const std::vector<std::string>& radioPhones();

 private:
  std::string phone_set_;
  std::vector<std::string> visemes_;
  int silence_ = -1;
  std::map<std::string, std::vector<int>> phones_;
};

}  // namespace miketalk
