// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include <string>

#include "common/error.h"
#include "tts/festival_uri.h"

using miketalk::festivalUri;
using miketalk::parseFestivalUri;

namespace {
std::string messageOf(const std::string& uri) {
  try {
    parseFestivalUri(uri);
  } catch (const miketalk::Error& e) {
    return e.describe();
  }
  return "(no error)";
}
}  // namespace

TEST(FestivalUri, PlainTextAfterTheScheme) {
  miketalk::FestivalUri u = parseFestivalUri("festival:Hello%20world");
  EXPECT_EQ(u.text, "Hello world");
  EXPECT_FALSE(u.voice.has_value());
  EXPECT_FALSE(u.rate.has_value());
  EXPECT_EQ(parseFestivalUri("festival://Hi%21").text, "Hi!");
  EXPECT_EQ(parseFestivalUri("FESTIVAL:x").text, "x");
}

TEST(FestivalUri, Parameters) {
  miketalk::FestivalUri u =
      parseFestivalUri("festival:?text=%22%29%20(system%20x)&voice=kal_diphone&rate=1.5");
  EXPECT_EQ(u.text, "\") (system x)");
  EXPECT_EQ(u.voice.value_or(""), "kal_diphone");
  EXPECT_EQ(u.rate.value_or(0), 1.5);
}

TEST(FestivalUri, RoundTrips) {
  const std::string text = "A & B = 50% \"quoted\" (paren) ?";
  miketalk::FestivalUri u = parseFestivalUri(festivalUri(text, "cmu_us_slt_arctic_hts", 0.75));
  EXPECT_EQ(u.text, text);
  EXPECT_EQ(u.voice.value_or(""), "cmu_us_slt_arctic_hts");
  EXPECT_EQ(u.rate.value_or(0), 0.75);
}

TEST(FestivalUri, RejectsWithTheUriAndWhatIsWrong) {
  EXPECT_EQ(messageOf("file:///x"),
            "file:///x: Not a festival: URI; write festival:TEXT or festival:?text=TEXT&voice=NAME&rate=R.");
  EXPECT_EQ(
      messageOf("festival:?text=a&pitch=2"),
      "festival:?text=a&pitch=2: The URI has an unknown parameter \"pitch\"; festival: URIs take text, voice "
      "and rate.");
  EXPECT_EQ(
      messageOf("festival:?rate=fast"),
      "festival:?rate=fast: The URI's rate \"fast\" is not a number; give a speaking-rate factor like 1.5.");
  EXPECT_EQ(messageOf("festival:?rate=9"),
            "rate: Speaking rate 9 is out of range; use a factor from 0.25 to 4 (1 is the voice's own).");
  EXPECT_EQ(messageOf("festival:%zz"),
            "festival:%zz: The URI has invalid percent-encoding; encode the text with %XX escapes.");
}
