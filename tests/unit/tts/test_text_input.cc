// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include <string>

#include "tts/text_input.h"

using miketalk::isBlank;
using miketalk::nextPieceEnd;
using miketalk::prepareText;

TEST(TextInput, KeepsSchemeLookingTextAsItIs) {
  const std::string text = "\") (system \"touch /tmp/x\") (\" \\ (( '";
  miketalk::PreparedText p = prepareText(text);
  EXPECT_EQ(p.text, text);
  EXPECT_EQ(p.invalid_utf8_bytes, 0u);
  EXPECT_EQ(p.control_chars, 0u);
}

TEST(TextInput, NulAndControlsBecomeSpaces) {
  static const char kRaw[] = "Hello\0world\x01!\t\n";
  const std::string text(kRaw, sizeof(kRaw) - 1);
  miketalk::PreparedText p = prepareText(text);
  EXPECT_EQ(p.text, "Hello world !\t\n");
  EXPECT_EQ(p.control_chars, 2u);
  EXPECT_EQ(p.invalid_utf8_bytes, 0u);
}

TEST(TextInput, InvalidUtf8BecomesSpacesAndValidUtf8Stays) {
  const std::string text = "caf\xc3\xa9 \xff\xfe ok \xe2\x82";  // é valid, ff fe invalid, truncated euro sign
  miketalk::PreparedText p = prepareText(text);
  EXPECT_EQ(p.text, "caf\xc3\xa9    ok   ");
  EXPECT_EQ(p.invalid_utf8_bytes, 4u);
  EXPECT_EQ(p.first_invalid_offset, 6u);
}

TEST(TextInput, Blank) {
  EXPECT_TRUE(isBlank(""));
  EXPECT_TRUE(isBlank(" \t\r\n "));
  EXPECT_FALSE(isBlank("  .  "));
}

TEST(TextInput, PiecesEndAfterATokenAndGiveWhitespaceRunsToTheNext) {
  const std::string text = "aaaa bbbb\n\ncccc dddd";
  // Target 6 lands inside "bbbb": the piece ends after it; the two newlines go to the next.
  EXPECT_EQ(nextPieceEnd(text, 0, 6), 9u);
  // Target 10 lands in the newlines: back to the start of the run.
  EXPECT_EQ(nextPieceEnd(text, 0, 10), 9u);
  // A piece of only whitespace so far takes the run and the token after it.
  EXPECT_EQ(nextPieceEnd(text, 9, 1), 15u);
  EXPECT_EQ(nextPieceEnd(text, 15, 100), text.size());
  EXPECT_EQ(nextPieceEnd(text, text.size(), 4), text.size());
  // Concatenated pieces are the text, each but the last ends before whitespace.
  std::string again;
  for (size_t pos = 0; pos < text.size();) {
    size_t end = nextPieceEnd(text, pos, 3);
    ASSERT_GT(end, pos);
    if (end < text.size()) {
      EXPECT_TRUE(text[end] == ' ' || text[end] == '\n');
      EXPECT_FALSE(text[end - 1] == ' ' || text[end - 1] == '\n');
    }
    again += text.substr(pos, end - pos);
    pos = end;
  }
  EXPECT_EQ(again, text);
}
