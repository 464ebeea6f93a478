// SPDX-License-Identifier: LGPL-2.1-or-later
// festival_text.h: what of a text reaches Festival, exactly.
#include "tts/festival_text.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using miketalk::festivalText;
using miketalk::FestivalText;

namespace {

using Spellings = std::vector<std::pair<std::string, std::string>>;

}  // namespace

TEST(FestivalText, PlainAsciiPassesUnchanged) {
  const std::string text = "Hello, world.\n\nA (quoted) \"word\" & 5% more: OK?";
  FestivalText t = festivalText(text);
  EXPECT_EQ(t.text, text);
  EXPECT_EQ(t.warnings, std::vector<std::string>());
  EXPECT_EQ(t.spellings, Spellings());
}

TEST(FestivalText, PunctuationOnlyWordsJoinTheWordBeforeOrGo) {
  EXPECT_EQ(festivalText(".").text, "");
  // White space stays (two newlines end an utterance); a word's own goes
  // to the white space after it.
  EXPECT_EQ(festivalText(" . , ; ").text, "    ");
  EXPECT_EQ(festivalText("Hello . World --").text, "Hello.  World-- ");
  EXPECT_EQ(festivalText("-- Hi ?!").text, " Hi?! ");
  // Symbols Festival does say stay words.
  EXPECT_EQ(festivalText("& % $ + =").text, "& % $ + =");
}

TEST(FestivalText, UnicodeSpacesAreSpacesAndLettersAreSpelledInAscii) {
  FestivalText t =
      festivalText("Hello\xc2\xa0world \xe2\x80\x83 caf\xc3\xa9, \xe2\x80\x9cZ\xc3\xbcrich\xe2\x80\x9d");
  EXPECT_EQ(t.text, "Hello world   cafe, \"Zurich\"");
  EXPECT_EQ(t.warnings, std::vector<std::string>());
  EXPECT_EQ(t.spellings, (Spellings{{"Zurich", "Z\xc3\xbcrich"}, {"cafe", "caf\xc3\xa9"}}));
  EXPECT_EQ(festivalText("\xc2\xa0").text, " ");
}

TEST(FestivalText, AmbiguousSpellingsAreNotListed) {
  // "cafe" stands for two spellings here: Festival's word keeps its own.
  EXPECT_EQ(festivalText("caf\xc3\xa9 cafe").spellings, Spellings());
  EXPECT_EQ(festivalText("caf\xc3\xa9 caf\xc3\xa8").spellings, Spellings());
  EXPECT_EQ(festivalText("caf\xc3\xa9 caf\xc3\xa9.").spellings, (Spellings{{"cafe", "caf\xc3\xa9"}}));
}

TEST(FestivalText, CharactersWithNoAsciiSpellingAreLeftOutWithOneWarning) {
  FestivalText t = festivalText("\xe2\x99\xaa la \xe2\x99\xaa \xe4\xb8\xad");
  EXPECT_EQ(t.text, " la  ");
  EXPECT_EQ(t.warnings, (std::vector<std::string>{
                            "Festival cannot say \xe2\x99\xaa (U+266A), \xe4\xb8\xad (U+4E2D); left out of "
                            "the speech."}));
}

TEST(FestivalText, WordsOverTheLimitAreLeftOutWithTheirLengthAndStart) {
  const std::string limit(miketalk::kMaxWordChars, 'b');
  EXPECT_EQ(festivalText("a " + limit + " c").text, "a " + limit + " c");
  FestivalText t = festivalText("a " + std::string(8000, 'x') + " c");
  EXPECT_EQ(t.text, "a  c");
  EXPECT_EQ(t.warnings,
            (std::vector<std::string>{"A word of 8000 characters (\"xxxxxxxxxxxxxxxxxxxx...\") was left "
                                      "out: Festival speaks words of up to 100 characters. Put spaces "
                                      "in it to have it spoken."}));
  // Characters, not bytes: 101 two-byte letters are over the limit.
  std::string long_accented;
  for (int i = 0; i < 101; ++i) long_accented += "\xc3\xa9";
  EXPECT_EQ(festivalText(long_accented).text, "");
}
