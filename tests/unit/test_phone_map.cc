// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/data_dir.h"
#include "common/error.h"
#include "phones/phone_map.h"

using miketalk::Error;
using miketalk::PhoneMap;

namespace {

PhoneMap radioMap() { return PhoneMap::load(miketalk::phoneMapPath("radio")); }

std::string messageOf(const std::string& text) {
  try {
    PhoneMap::parse(text, "test.phonemap");
  } catch (const Error& e) {
    return e.describe();
  }
  return "(no error)";
}

const char* kMinimal = "[map]\nversion=1\nphone-set=x\nvisemes=a;#\nsilence-viseme=#\n[phones]\n";

}  // namespace

TEST(PhoneMap, RadioMapCoversEveryRadioPhone) {
  const PhoneMap map = radioMap();
  EXPECT_EQ(map.phoneSet(), "radio");
  EXPECT_EQ(PhoneMap::radioPhones().size(), 50u);
  EXPECT_EQ(map.unmappedPhones(PhoneMap::radioPhones()), std::vector<std::string>{});
}

TEST(PhoneMap, RadioMapHasThePapersSixteenVisemes) {
  const PhoneMap map = radioMap();
  const std::vector<std::string> expected = {"p",  "f",  "t",  "w",  "ch", "k",    "i",    "e",
                                             "aa", "uh", "@@", "oo", "u",  "w-au", "o-ou", "#"};
  EXPECT_EQ(map.visemes(), expected);
  EXPECT_EQ(map.visemes()[map.silenceViseme()], "#");
  EXPECT_EQ(map.missingVisemes(expected), std::vector<std::string>{});
}

TEST(PhoneMap, TableOfDesignMd) {
  const PhoneMap map = radioMap();
  auto single = [&](const char* phone) {
    const auto* t = map.targets(phone);
    EXPECT_NE(t, nullptr) << phone;
    if (t == nullptr || t->size() != 1) return std::string("?");
    return map.visemes()[(*t)[0]];
  };
  EXPECT_EQ(single("m"), "p");
  EXPECT_EQ(single("em"), "p");
  EXPECT_EQ(single("v"), "f");
  EXPECT_EQ(single("dx"), "t");
  EXPECT_EQ(single("r"), "w");
  EXPECT_EQ(single("zh"), "ch");
  EXPECT_EQ(single("hh"), "k");
  EXPECT_EQ(single("nx"), "k");
  EXPECT_EQ(single("iy"), "i");
  EXPECT_EQ(single("ae"), "e");
  EXPECT_EQ(single("aa"), "aa");
  EXPECT_EQ(single("ax"), "uh");
  EXPECT_EQ(single("axr"), "@@");
  EXPECT_EQ(single("ao"), "oo");
  EXPECT_EQ(single("uw"), "u");
  EXPECT_EQ(single("pau"), "#");
  EXPECT_EQ(single("h#"), "#");
  EXPECT_EQ(single("brth"), "#");
}

TEST(PhoneMap, DiphthongsAreTwoTargets) {
  const PhoneMap map = radioMap();
  auto pair = [&](const char* phone) {
    const auto* t = map.targets(phone);
    if (t == nullptr || t->size() != 2) return std::string("?");
    return map.visemes()[(*t)[0]] + "," + map.visemes()[(*t)[1]];
  };
  EXPECT_EQ(pair("ey"), "e,i");
  EXPECT_EQ(pair("ay"), "e,i");
  EXPECT_EQ(pair("oy"), "oo,i");
  EXPECT_EQ(pair("aw"), "e,w-au");
  EXPECT_EQ(pair("ow"), "o-ou,u");
}

TEST(PhoneMap, UnknownPhoneIsNull) { EXPECT_EQ(radioMap().targets("xx"), nullptr); }

TEST(PhoneMap, ReportsMissingVisemesOfAModel) {
  const PhoneMap map = radioMap();
  const std::vector<std::string> model = {"p", "f",  "t",  "w",  "ch", "k", "i",
                                          "e", "aa", "uh", "@@", "oo", "u", "#"};
  EXPECT_EQ(map.missingVisemes(model), (std::vector<std::string>{"w-au", "o-ou"}));
}

TEST(PhoneMap, RejectsMissingFile) {
  try {
    PhoneMap::load("/nonexistent/dir/x.phonemap");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "/nonexistent/dir/x.phonemap");
    EXPECT_STREQ(e.what(), "the phone map is missing; check the path");
  }
}

TEST(PhoneMap, RejectsMalformedMaps) {
  EXPECT_EQ(messageOf(std::string(kMinimal) + "b=zz\n"),
            "test.phonemap: phone 'b' maps to 'zz', which is not one of the visemes in [map] visemes");
  EXPECT_EQ(messageOf(std::string(kMinimal) + "b=a;a;a\n"),
            "test.phonemap: phone 'b' must map to one viseme, or two for a diphthong (got 3)");
  EXPECT_EQ(messageOf("[map]\nversion=2\n"),
            "test.phonemap: phone map version 2 is not supported (this build reads version 1)");
  EXPECT_EQ(messageOf("[map]\nversion=1\nphone-set=x\nvisemes=a;a\nsilence-viseme=a\n"),
            "test.phonemap: viseme 'a' is listed twice in [map] visemes");
  EXPECT_EQ(messageOf("[map]\nversion=1\nphone-set=x\nvisemes=a\nsilence-viseme=q\n[phones]\nb=a\n"),
            "test.phonemap: silence-viseme 'q' is not one of the visemes in [map] visemes");
  EXPECT_EQ(messageOf(kMinimal), "test.phonemap: phone map's [phones] group maps no phones");
  EXPECT_NE(messageOf("not a key file").find("not a valid key file"), std::string::npos);
  EXPECT_EQ(messageOf(std::string("[map]\0x", 8)),
            "test.phonemap: phone map contains a NUL byte; it must be a UTF-8 key file");
}

TEST(PhoneMap, AcceptsMinimalMap) {
  const PhoneMap map = PhoneMap::parse(std::string(kMinimal) + "b=a\nc=a;#\n", "t");
  ASSERT_NE(map.targets("c"), nullptr);
  EXPECT_EQ(*map.targets("c"), (std::vector<int>{0, 1}));
}
