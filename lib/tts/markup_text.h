// SPDX-License-Identifier: LGPL-2.1-or-later
// Timed text arrives on festivalsrc's `text` pad as text/x-raw in UTF-8 or
// in Pango markup; Festival needs the plain text of the markup.
#pragma once

#include <string>

namespace miketalk {

// The character data of Pango markup (tags dropped, entities such as &amp;
// decoded), as spoken. Throws miketalk::Error naming the fault when the
// markup is not well-formed (an unclosed tag, a bad entity, invalid UTF-8).
std::string markupText(const std::string& markup);

}  // namespace miketalk
