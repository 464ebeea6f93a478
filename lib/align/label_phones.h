// SPDX-License-Identifier: LGPL-2.1-or-later
// The names label files give phones and visemes, mapped to Festival's radio
// phone set (the `phone-set` of every miketalk/utterance event). The tables
// are in docs/speechalign.md; keep the two in step.
#pragma once

#include <string>

namespace miketalk {

// A phone label as aligners write them: radio / ARPAbet (any case, stress
// digits dropped: "AH0" -> "ah"), TIMIT's extras ("bcl" -> "b", "ix" ->
// "ih"), the IPA of Montreal Forced Aligner's English models ("ʃ" -> "sh",
// "aɪ" -> "ay"), or a silence ("", "sil", "sp", "spn", "<sil>", "h#" ->
// "pau"). Empty result: not a phone we know.
std::string radioPhoneForLabel(const std::string& label);

// The radio phone standing for a viseme of the other systems (each viseme
// class becomes its most typical phone, whose radio viseme is the same
// mouth). Empty result: not a viseme of that system.
std::string radioPhoneForPollyViseme(const std::string& viseme);  // "p", "t", "S", ..., "sil"
std::string radioPhoneForAzureViseme(long id);                    // 0..21
std::string radioPhoneForRhubarbShape(const std::string& shape);  // "A".."H", "X"

}  // namespace miketalk
