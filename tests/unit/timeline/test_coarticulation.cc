// SPDX-License-Identifier: LGPL-2.1-or-later
// Coarticulation over generated utterances: normalisation, the limit of
// four, closures and tucks at weight 1, exact dominance values, the shipped
// data, and bad data refused naming file, phone and field.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "common/data_dir.h"
#include "common/error.h"
#include "timeline/coarticulation.h"

namespace miketalk {
namespace {

const PhoneMap& radioMap() {
  static const PhoneMap map = PhoneMap::load(phoneMapPath("radio"));
  return map;
}
const DominanceTable& radioTable() {
  static const DominanceTable table = DominanceTable::load(dominancePath("radio"), radioMap());
  return table;
}
int vis(const char* name) { return radioMap().visemeIndex(name); }

constexpr int64_t kMs = 1000000;

UtteranceTimeline utterance(const std::vector<std::pair<std::string, int64_t>>& phones_ms) {
  UtteranceTimeline u;
  u.sample_rate = 16000;
  u.phone_set = "radio";
  int64_t t = 0;
  for (const auto& [name, ms] : phones_ms) {
    u.phones.push_back({name, t, t + ms * kMs});
    t += ms * kMs;
  }
  u.samples = t / kMs * 16;
  return u;
}

// Random phones of the radio set (no std:: distribution: the same everywhere).
UtteranceTimeline generated(uint64_t seed, int phones) {
  std::mt19937_64 rng(seed);
  const auto& all = PhoneMap::radioPhones();
  std::vector<std::pair<std::string, int64_t>> p{{"pau", 200}};
  for (int k = 0; k < phones; ++k) p.emplace_back(all[rng() % all.size()], 40 + int64_t(rng() % 161));
  p.emplace_back("pau", 200);
  return utterance(p);
}

std::string errorOf(const std::string& text) {
  try {
    DominanceTable::parse(text, "test.dominance", radioMap());
  } catch (const Error& e) {
    return e.describe();
  }
  return "<no error>";
}

const char kHeader[] =
    "[dominance]\nversion=1\nphone-set=radio\n[class:default]\nmagnitude=0.5\nanticipation=12\ncarryover="
    "12\nexponent=1\n";

TEST(Coarticulation, ShippedDataCoversEveryRadioPhone) {
  for (const std::string& ph : PhoneMap::radioPhones())
    EXPECT_NE(radioTable().find(ph), nullptr) << ph << " has no dominance class in radio.dominance";
  EXPECT_TRUE(radioTable().find("p")->must_reach);
  EXPECT_TRUE(radioTable().find("v")->must_reach);
  EXPECT_FALSE(radioTable().find("t")->must_reach);
}

TEST(Coarticulation, WeightsAreNormalisedAtMostFourAndSorted) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const UtteranceTimeline u = generated(seed, 30);
    const Coarticulation c(u, radioMap(), radioTable());
    EXPECT_TRUE(c.warnings().empty());
    for (int64_t t = 0; t <= u.phones.back().end_ns; t += 3 * kMs) {
      const auto w = c.at(t);
      ASSERT_GE(w.size(), 1u);
      ASSERT_LE(w.size(), 4u) << "seed " << seed << " t " << t;
      double sum = 0;
      std::set<int> seen;
      for (size_t k = 0; k < w.size(); ++k) {
        EXPECT_GT(w[k].weight, 0.0);
        if (k) {
          EXPECT_GE(w[k - 1].weight, w[k].weight);
        }
        EXPECT_TRUE(seen.insert(w[k].viseme).second) << "viseme listed twice";
        sum += w[k].weight;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
    }
  }
}

TEST(Coarticulation, EveryClosureAndTuckIsShownAtWeightOneOnItsNearestFrame) {
  // 30 fps: frame k at k * 1e9 / 30 ns, standing for half a frame each side.
  for (uint64_t seed = 100; seed < 120; ++seed) {
    const UtteranceTimeline u = generated(seed, 40);
    const Coarticulation c(u, radioMap(), radioTable());
    size_t shown = 0, expected = 0;
    for (const CoarticulationTarget& t : c.targets()) {
      if (!t.params.must_reach) continue;
      ++expected;
      // At the centre itself: that viseme alone.
      const auto w = c.at(t.centre_ns);
      ASSERT_EQ(w.size(), 1u) << u.phones[size_t(t.phone)].name << " at " << t.centre_ns;
      EXPECT_EQ(w[0].viseme, t.viseme);
      EXPECT_EQ(w[0].weight, 1.0);
      // And on the frame whose window holds it.
      const int64_t k = (t.centre_ns * 30 + 500000000) / 1000000000;
      const int64_t frame = k * 1000000000 / 30;
      const auto f = c.atFrame(frame, 1000000000 / 60);
      if (f.size() == 1 && f[0].viseme == t.viseme && f[0].weight == 1.0) ++shown;
    }
    EXPECT_GT(expected, 0u);
    EXPECT_EQ(shown, expected) << "seed " << seed;
  }
}

TEST(Coarticulation, ALabiodentalReachesTheTuck) {
  const UtteranceTimeline u = utterance({{"pau", 100}, {"iy", 90}, {"f", 60}, {"iy", 90}, {"pau", 100}});
  const Coarticulation c(u, radioMap(), radioTable());
  const int64_t centre = (100 + 90 + 30) * kMs;
  const auto w = c.at(centre);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].viseme, vis("f"));
  // 10 ms off the centre the others come back, continuously.
  const auto near = c.at(centre + 10 * kMs);
  EXPECT_EQ(near[0].viseme, vis("f"));
  EXPECT_GT(near[0].weight, 0.7);
  EXPECT_LT(near[0].weight, 1.0);
}

TEST(Coarticulation, AShortAlveolarBetweenVowelsIsNotFullyArticulated) {
  const UtteranceTimeline u = utterance({{"pau", 100}, {"aa", 120}, {"t", 40}, {"aa", 120}, {"pau", 100}});
  const Coarticulation c(u, radioMap(), radioTable());
  const int64_t centre = (100 + 120 + 20) * kMs;
  const auto w = c.at(centre);
  ASSERT_EQ(w[0].viseme, vis("aa"));
  double t = 0;
  for (const auto& e : w)
    if (e.viseme == vis("t")) t = e.weight;
  // aa: 0.7 * exp(-11 * 0.08) twice; t: 0.25; pau (held: from its edge,
  // 140 ms away) 0.6 * exp(-10 * 0.14) twice.
  const double aa = 2 * 0.7 * std::exp(-11 * 0.080), pau = 2 * 0.6 * std::exp(-10 * 0.140);
  EXPECT_NEAR(t, 0.25 / (aa + 0.25 + pau), 1e-9);
  EXPECT_LT(t, 0.3);
  // The pairwise plan goes all the way to t.
  const auto p = c.pairwiseAt(centre);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].viseme, vis("t"));
}

TEST(Coarticulation, DominanceFollowsTheFormula) {
  DominanceParams p;
  p.magnitude = 0.8;
  p.anticipation = 6;
  p.carryover = 10;
  p.exponent = 1.5;
  EXPECT_DOUBLE_EQ(p.dominance(0), 0.8);
  EXPECT_DOUBLE_EQ(p.dominance(-50 * kMs), 0.8 * std::exp(-std::pow(6 * 0.05, 1.5)));
  EXPECT_DOUBLE_EQ(p.dominance(50 * kMs), 0.8 * std::exp(-std::pow(10 * 0.05, 1.5)));
}

TEST(Coarticulation, OnlyTheStrongestFourAreKept) {
  // Six visemes with flat dominances (rates 0) of distinct magnitudes.
  const std::string text =
      std::string(kHeader) +
      "[class:all]\nphones=iy;eh;aa;ax;er;ao\nmagnitude=1\nanticipation=0\ncarryover=0\nexponent=1\n"
      "[phone:iy]\nmagnitude=6\n[phone:eh]\nmagnitude=5\n[phone:aa]\nmagnitude=4\n"
      "[phone:ax]\nmagnitude=3\n[phone:er]\nmagnitude=2\n";
  const DominanceTable table = DominanceTable::parse(text, "test.dominance", radioMap());
  const UtteranceTimeline u =
      utterance({{"iy", 50}, {"eh", 50}, {"aa", 50}, {"ax", 50}, {"er", 50}, {"ao", 50}});
  const Coarticulation c(u, radioMap(), table);
  const auto w = c.at(10 * kMs);
  ASSERT_EQ(w.size(), 4u);
  const int expect[4] = {vis("i"), vis("e"), vis("aa"), vis("uh")};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(w[size_t(k)].viseme, expect[k]);
    EXPECT_DOUBLE_EQ(w[size_t(k)].weight, (6.0 - k) / 18.0);
  }
}

TEST(Coarticulation, ADiphthongIsTwoTargetsAtItsQuarters) {
  const UtteranceTimeline u = utterance({{"pau", 100}, {"ay", 200}, {"pau", 100}});
  const Coarticulation c(u, radioMap(), radioTable());
  ASSERT_EQ(c.targets().size(), 4u);
  EXPECT_EQ(c.targets()[1].viseme, vis("e"));
  EXPECT_EQ(c.targets()[1].centre_ns, 150 * kMs);
  EXPECT_EQ(c.targets()[2].viseme, vis("i"));
  EXPECT_EQ(c.targets()[2].centre_ns, 250 * kMs);
}

TEST(Coarticulation, APhoneWithoutEntryTakesTheDefaultWithAWarning) {
  const DominanceTable table = DominanceTable::parse(kHeader, "test.dominance", radioMap());
  const UtteranceTimeline u = utterance({{"pau", 100}, {"hh", 50}, {"aa", 100}, {"hh", 50}});
  const Coarticulation c(u, radioMap(), table);
  // One warning per phone, in order of first use.
  ASSERT_EQ(c.warnings().size(), 3u);
  EXPECT_EQ(c.warnings()[2], "phone 'aa' has no dominance entry in test.dominance; it takes [class:default]");
  EXPECT_EQ(c.warnings()[0],
            "phone 'pau' has no dominance entry in test.dominance; it takes [class:default]");
  EXPECT_EQ(c.warnings()[1], "phone 'hh' has no dominance entry in test.dominance; it takes [class:default]");
  EXPECT_DOUBLE_EQ(c.targets()[1].params.magnitude, 0.5);
}

TEST(Coarticulation, BadDataIsRefusedNamingFilePhoneAndField) {
  const std::string cls = "[class:stops]\nphones=p;b\n";
  EXPECT_EQ(errorOf(std::string(kHeader) + cls + "magnitude=1\ncarryover=5\nexponent=1\n"),
            "test.dominance: [class:stops] (phones p, b) field anticipation: The dominance data lacks field "
            "'anticipation'; give it a rate in 1/s from 0 to 1000.");
  EXPECT_EQ(
      errorOf(std::string(kHeader) + cls + "magnitude=1\nanticipation=-3\ncarryover=5\nexponent=1\n"),
      "test.dominance: [class:stops] (phones p, b) field anticipation: The dominance field 'anticipation' is "
      "-3.000000; it must be a rate in 1/s from 0 to 1000.");
  EXPECT_EQ(errorOf(std::string(kHeader) + cls + "magnitude=nan\nanticipation=3\ncarryover=5\nexponent=1\n"),
            "test.dominance: [class:stops] (phones p, b) field magnitude: The dominance field 'magnitude' is "
            "nan; it "
            "must be above 0 and at most 100.");
  EXPECT_EQ(errorOf(std::string(kHeader) + cls + "magnitude=1\nanticipation=3\ncarryover=5\nexponent=0\n"),
            "test.dominance: [class:stops] (phones p, b) field exponent: The dominance field 'exponent' is "
            "0.000000; "
            "it must be above 0 and at most 4.");
  EXPECT_EQ(errorOf(std::string(kHeader) + cls + "magnitude=1\nanticipation=fast\ncarryover=5\nexponent=1\n")
                .rfind("test.dominance: [class:stops] (phones p, b) field anticipation: The dominance field "
                       "'anticipation' is "
                       "not a number (",
                       0),
            0u);
  EXPECT_EQ(errorOf(std::string(kHeader) + "[phone:t]\ncarryover=-1\n"),
            "test.dominance: [phone:t] phone t field carryover: The dominance field 'carryover' is "
            "-1.000000; it must "
            "be a rate in 1/s from 0 to 1000.");
  EXPECT_EQ(errorOf(std::string(kHeader) +
                    "[class:x]\nphones=p;zz\nmagnitude=1\nanticipation=3\ncarryover=5\nexponent=1\n"),
            "test.dominance: [class:x] phone zz field phones: The dominance data names phone 'zz', which the "
            "phone map "
            "for 'radio' lacks; remove it or add it to the map.");
  EXPECT_EQ(
      errorOf(std::string(kHeader) +
              "[class:x]\nphones=p\nmagnitude=1\nanticipation=3\ncarryover=5\nexponent=1\n"
              "[class:y]\nphones=m;p\nmagnitude=1\nanticipation=3\ncarryover=5\nexponent=1\n"),
      "test.dominance: [class:y] phone p field phones: Phone 'p' is in two dominance classes ('x' and 'y'); "
      "keep it in one.");
  EXPECT_EQ(errorOf(std::string(kHeader) + cls +
                    "magnitude=1\nanticipation=3\ncarryover=5\nexponent=1\nanticipaton=2\n"),
            "test.dominance: [class:stops] (phones p, b) field anticipaton: Unknown dominance field "
            "'anticipaton'; the "
            "fields are phones, magnitude, anticipation, carryover, exponent, must-reach, hold.");
  EXPECT_EQ(
      errorOf("[dominance]\nversion=1\nphone-set=radio\n"),
      "test.dominance: [class:default]: The dominance data needs a [class:default] for phones in no class.");
  EXPECT_EQ(errorOf("[dominance]\nversion=1\nphone-set=mrpa\n"),
            "test.dominance: [dominance] field phone-set: The dominance data is for phone set 'mrpa' but the "
            "phone map "
            "is for 'radio'; use the dominance file beside the map.");
  EXPECT_EQ(errorOf(std::string(kHeader) + "[stops]\n"),
            "test.dominance: [stops]: Unknown section [stops]; the dominance data has [dominance], "
            "[class:NAME] and "
            "[phone:NAME].");
}

TEST(Coarticulation, AMissingFileIsNamed) {
  try {
    DominanceTable::load("/nonexistent/radio.dominance", radioMap());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "/nonexistent/radio.dominance");
  }
}

}  // namespace
}  // namespace miketalk
