// SPDX-License-Identifier: LGPL-2.1-or-later
// festival: URIs, so that URI-driven programs (playbin, gst-play-1.0) can
// use festivalsrc: `festival:Hello%20world` speaks the text with the
// default voice; `festival:?text=Hello%20world&voice=kal_diphone&rate=1.5`
// sets the voice and rate too. Values are percent-encoded (RFC 3986).
#pragma once

#include <optional>
#include <string>

namespace miketalk {

struct FestivalUri {
  std::string text;
  std::optional<std::string> voice;
  std::optional<double> rate;
};

// Throws miketalk::Error naming the URI and what is wrong with it: another
// scheme, an unknown parameter, a rate that is not a number or is outside
// kMinSpeakingRate..kMaxSpeakingRate, bad percent-encoding.
FestivalUri parseFestivalUri(const std::string& uri);

// The URI parseFestivalUri() reads back as (text, voice, rate).
std::string festivalUri(const std::string& text, const std::string& voice, double rate);

}  // namespace miketalk
