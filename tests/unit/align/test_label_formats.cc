// SPDX-License-Identifier: LGPL-2.1-or-later
// Label-file readers against files written from each format's specification
// (tests/unit/align/data), and their rejections of bad input.
#include <glib.h>
#include <glib/gstdio.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/label_phones.h"
#include "common/error.h"

namespace miketalk {
namespace {

using Phones = std::vector<std::tuple<std::string, int64_t, int64_t>>;
using Words = std::vector<std::tuple<std::string, int64_t, int64_t>>;

constexpr int64_t ms(int64_t v) { return v * 1000000; }

std::string dataPath(const std::string& name) {
  const char* src = std::getenv("MIKETALK_SOURCE_DIR");
  return std::string(src != nullptr ? src : ".") + "/tests/unit/align/data/" + name;
}

Phones phones(const LabelTrack& t) {
  Phones out;
  for (const auto& p : t.phones) out.emplace_back(p.phone, p.start_ns, p.end_ns);
  return out;
}

Words words(const LabelTrack& t) {
  Words out;
  for (const auto& w : t.words) out.emplace_back(w.text, w.start_ns, w.end_ns);
  return out;
}

// The phones every "hello" file here describes.
const Phones kHello = {{"pau", 0, ms(250)},     {"hh", ms(250), ms(330)}, {"ax", ms(330), ms(400)},
                       {"l", ms(400), ms(500)}, {"ow", ms(500), ms(700)}, {"pau", ms(700), ms(1200)}};

// The message of the Error `f` throws ("" when it throws none).
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.describe();
  }
  return "";
}

TEST(DecimalTime, ParsesExactly) {
  EXPECT_EQ(parseDecimalSeconds("0.287125"), 287125000);
  EXPECT_EQ(parseDecimalSeconds("12"), ms(12000));
  EXPECT_EQ(parseDecimalSeconds(".25"), ms(250));
  EXPECT_EQ(parseDecimalSeconds("1.0000000005"), 1000000001);  // half a ns rounds up
  EXPECT_EQ(parseDecimalSeconds("1.0000000004999"), 1000000000);
  EXPECT_EQ(parseDecimalSeconds("2.5e-05"), 25000);
  EXPECT_EQ(parseDecimalSeconds("0.1000000000000000055511151231257827"), ms(100));
  EXPECT_FALSE(parseDecimalSeconds("-1"));
  EXPECT_FALSE(parseDecimalSeconds(""));
  EXPECT_FALSE(parseDecimalSeconds("1.5s"));
  EXPECT_FALSE(parseDecimalSeconds("."));
  EXPECT_EQ(formatSeconds(287125000, 6), "0.287125");
  EXPECT_EQ(formatSeconds(1999999, 3), "0.002");
  EXPECT_EQ(formatSeconds(ms(61500), 0), "62");
}

TEST(LabelPhones, MapsTheAlignersNames) {
  EXPECT_EQ(radioPhoneForLabel("AH0"), "ah");
  EXPECT_EQ(radioPhoneForLabel("hh"), "hh");
  EXPECT_EQ(radioPhoneForLabel("sil"), "pau");
  EXPECT_EQ(radioPhoneForLabel("SP"), "pau");
  EXPECT_EQ(radioPhoneForLabel(""), "pau");
  EXPECT_EQ(radioPhoneForLabel("bcl"), "b");
  EXPECT_EQ(radioPhoneForLabel("ʃ"), "sh");
  EXPECT_EQ(radioPhoneForLabel("aɪ"), "ay");
  EXPECT_EQ(radioPhoneForLabel("xyz"), "");
  EXPECT_EQ(radioPhoneForPollyViseme("S"), "sh");
  EXPECT_EQ(radioPhoneForPollyViseme("sil"), "pau");
  EXPECT_EQ(radioPhoneForPollyViseme("Q"), "");
  EXPECT_EQ(radioPhoneForAzureViseme(21), "p");
  EXPECT_EQ(radioPhoneForAzureViseme(22), "");
  EXPECT_EQ(radioPhoneForRhubarbShape("G"), "f");
  EXPECT_EQ(radioPhoneForRhubarbShape("Y"), "");
}

TEST(LabelFormats, TextGridLongFormatPhoneAndWordTiers) {
  LabelTrack t = readLabelFile(dataPath("long.TextGrid"), LabelFormat::kAuto);
  EXPECT_EQ(t.format, "textgrid");
  EXPECT_EQ(phones(t), (Phones{{"pau", 0, ms(250)},
                               {"hh", ms(250), ms(330)},
                               {"ah", ms(330), ms(400)},
                               {"l", ms(400), ms(500)},
                               {"ow", ms(500), ms(700)},
                               {"pau", ms(700), ms(1200)}}));
  EXPECT_EQ(words(t), (Words{{"hello", ms(250), ms(700)}}));
}

TEST(LabelFormats, TextGridShortFormatIpaAndAPointTier) {
  LabelTrack t = readLabelFile(dataPath("short.TextGrid"), LabelFormat::kAuto);
  EXPECT_EQ(phones(t), (Phones{{"pau", 0, ms(250)},
                               {"sh", ms(250), ms(500)},
                               {"ay", ms(500), ms(700)},
                               {"pau", ms(700), ms(1200)}}));
  EXPECT_TRUE(t.words.empty());
}

TEST(LabelFormats, TextGridInUtf16AsPraatWritesIt) {
  std::ifstream in(dataPath("short.TextGrid"), std::ios::binary);
  std::string utf8((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  gsize n = 0;
  gchar* utf16 = g_convert(utf8.data(), utf8.size(), "UTF-16LE", "UTF-8", nullptr, &n, nullptr);
  ASSERT_NE(utf16, nullptr);
  std::string bytes = std::string("\xFF\xFE") + std::string(utf16, n);
  g_free(utf16);
  EXPECT_EQ(phones(parseLabels(bytes, "utf16.TextGrid", LabelFormat::kAuto)),
            phones(readLabelFile(dataPath("short.TextGrid"), LabelFormat::kAuto)));
}

TEST(LabelFormats, HtkLabIn100nsUnits) {
  LabelTrack t = readLabelFile(dataPath("hello.lab"), LabelFormat::kAuto);
  EXPECT_EQ(t.format, "htk");
  EXPECT_EQ(phones(t), kHello);
}

TEST(LabelFormats, HtsFullContextLabelsGiveTheCentrePhone) {
  LabelTrack t = readLabelFile(dataPath("full-context.lab"), LabelFormat::kHtkLab);
  EXPECT_EQ(phones(t), (Phones{{"pau", 0, ms(250)}, {"hh", ms(250), ms(330)}, {"ax", ms(330), ms(400)}}));
}

TEST(LabelFormats, AudacityLabelsSkipSpectralLines) {
  LabelTrack t = readLabelFile(dataPath("audacity.txt"), LabelFormat::kAuto);
  EXPECT_EQ(t.format, "audacity");
  EXPECT_EQ(phones(t), (Phones{{"hh", ms(250), ms(330)},
                               {"ah", ms(330), ms(400)},
                               {"l", ms(400), ms(500)},
                               {"ow", ms(500), ms(700)}}));
}

TEST(LabelFormats, FestivalSegsEndTimes) {
  LabelTrack t = readLabelFile(dataPath("hello.segs"), LabelFormat::kAuto);
  EXPECT_EQ(t.format, "festival-segs");
  EXPECT_EQ(phones(t), kHello);
}

TEST(LabelFormats, PollySpeechMarksVisemesAndWords) {
  LabelTrack t = readLabelFile(dataPath("polly.marks"), LabelFormat::kAuto);
  EXPECT_EQ(t.format, "polly");
  EXPECT_EQ(phones(t), (Phones{{"p", ms(6), ms(73)},
                               {"er", ms(73), ms(180)},
                               {"r", ms(180), ms(292)},
                               {"iy", ms(292), ms(373)},
                               {"k", ms(373), ms(460)},
                               {"aa", ms(460), ms(521)},
                               {"t", ms(521), ms(580)},
                               {"pau", ms(580), kOpenEnd}}));
  EXPECT_EQ(words(t), (Words{{"Mary", ms(6), ms(373)}, {"had", ms(373), ms(580)}}));
}

TEST(LabelFormats, AzureVisemeEventsInTicks) {
  LabelTrack t = readLabelFile(dataPath("azure.json"), LabelFormat::kAuto);
  EXPECT_EQ(t.format, "azure");
  EXPECT_EQ(phones(t), (Phones{{"pau", ms(50), ms(250)},
                               {"p", ms(250), ms(330)},
                               {"aa", ms(330), ms(600)},
                               {"pau", ms(600), kOpenEnd}}));
  // JSON lines and lower-case names too.
  LabelTrack lines =
      parseLabels("{\"audioOffset\": 0, \"visemeId\": 18}\n{\"audioOffset\": 1000000, \"visemeId\": 0}\n",
                  "lines.json", LabelFormat::kAzureVisemes);
  EXPECT_EQ(phones(lines), (Phones{{"f", 0, ms(100)}, {"pau", ms(100), kOpenEnd}}));
}

TEST(LabelFormats, RhubarbTsvAndJson) {
  LabelTrack tsv = readLabelFile(dataPath("rhubarb.tsv"), LabelFormat::kAuto);
  EXPECT_EQ(tsv.format, "rhubarb-tsv");
  EXPECT_EQ(phones(tsv), (Phones{{"pau", 0, ms(250)},
                                 {"p", ms(250), ms(330)},
                                 {"aa", ms(330), ms(500)},
                                 {"uw", ms(500), ms(700)},
                                 {"pau", ms(700), kOpenEnd}}));
  LabelTrack json = readLabelFile(dataPath("rhubarb.json"), LabelFormat::kAuto);
  EXPECT_EQ(json.format, "rhubarb-json");
  EXPECT_EQ(phones(json), (Phones{{"pau", 0, ms(250)},
                                  {"t", ms(250), ms(330)},
                                  {"eh", ms(330), ms(500)},
                                  {"ao", ms(500), ms(700)},
                                  {"pau", ms(700), ms(1200)}}));
}

TEST(LabelFormats, FormatNamesRoundTrip) {
  for (const char* n : {"auto", "textgrid", "htk", "audacity", "festival-segs", "polly", "azure",
                        "rhubarb-tsv", "rhubarb-json"})
    EXPECT_STREQ(labelFormatName(*labelFormatFromName(n)), n);
  EXPECT_FALSE(labelFormatFromName("srt"));
}

// Bad input (issue 12, section 4): each names the file and the line.
TEST(LabelFormatErrors, UnsortedLabels) {
  EXPECT_EQ(
      errorOf([] {
        parseLabels("0 2000000 hh\n4000000 5000000 ax\n1000000 2000000 l\n", "u.lab", LabelFormat::kHtkLab);
      }),
      "u.lab:3: the label 'l' starts at 0.100000 s, before the label 'ax' of line 2 (0.400000 s); labels "
      "must be sorted by time");
}

TEST(LabelFormatErrors, OverlappingLabels) {
  EXPECT_EQ(
      errorOf([] { parseLabels("0.1\t0.3\thh\n0.2\t0.4\tax\n", "o.txt", LabelFormat::kAudacity); }),
      "o.txt:2: the label 'ax' starts at 0.200000 s, before the label 'hh' of line 1 ends (0.300000 s); "
      "labels must not overlap");
}

TEST(LabelFormatErrors, EndBeforeStart) {
  EXPECT_EQ(errorOf([] { parseLabels("5000000 1000000 hh\n", "e.lab", LabelFormat::kHtkLab); }),
            "e.lab:1: the label 'hh' ends (0.100000 s) before it starts (0.500000 s); fix its times");
}

// Found by fuzz_label_files: a 20-digit time overflowed while it was read
// (UBSan: signed integer overflow), and one of 19 digits when scaled to ns.
TEST(LabelFormatErrors, HtkTimeTooLargeIsRefused) {
  EXPECT_EQ(errorOf([] { parseLabels("0 20033333333333333333 hh\n", "big.lab", LabelFormat::kHtkLab); }),
            "big.lab:1: '20033333333333333333' is not a time (an integer count of 100 ns units)");
  EXPECT_EQ(errorOf([] { parseLabels("0 4000000000000000000 hh\n", "big.lab", LabelFormat::kHtkLab); }),
            "big.lab:1: '4000000000000000000' is too large a time (in 100 ns units)");
}

// Found by fuzz_label_files' 10-minute run: Azure's 100 ns ticks overflowed
// when scaled to ns; Polly's milliseconds could too.
TEST(LabelFormatErrors, JsonTimesPastAnyRecordingAreRefused) {
  EXPECT_EQ(errorOf([] {
              parseLabels("[{\"AudioOffset\": 600000555555555550, \"VisemeId\": 0}]", "a.json",
                          LabelFormat::kAzureVisemes);
            }),
            "a.json: event 1: the viseme event's AudioOffset is past any recording's end");
  EXPECT_EQ(errorOf([] {
              parseLabels("{\"time\":9000000000000000,\"type\":\"viseme\",\"value\":\"p\"}\n", "p.marks",
                          LabelFormat::kPollyMarks);
            }),
            "p.marks:1: the speech mark's \"time\" is past any recording's end");
}

TEST(LabelFormatErrors, UnknownPhoneAndViseme) {
  EXPECT_EQ(errorOf([] { parseLabels("0 1000000 zzz\n", "p.lab", LabelFormat::kHtkLab); }),
            "p.lab:1: 'zzz' is not a phone speechalign knows; docs/speechalign.md lists the names it maps");
  EXPECT_EQ(
      errorOf([] { parseLabels("0.00\tA\n0.10\tQ\n", "r.tsv", LabelFormat::kRhubarbTsv); }),
      "r.tsv:2: 'Q' is not a Rhubarb mouth shape (A-H, X) speechalign knows; docs/speechalign.md lists the "
      "names it maps");
}

TEST(LabelFormatErrors, UnknownFormat) {
  EXPECT_EQ(
      errorOf([] { parseLabels("hello there\nthis is prose\n", "notes.txt", LabelFormat::kAuto); }),
      "notes.txt: speechalign could not tell the format of this label file; set labels-format to one of "
      "auto, textgrid, htk, audacity, festival-segs, polly, azure, rhubarb-tsv, rhubarb-json");
}

TEST(LabelFormatErrors, TruncatedFiles) {
  std::ifstream in(dataPath("long.TextGrid"));
  std::string grid((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string cut = grid.substr(0, grid.find("intervals [4]:"));
  EXPECT_EQ(errorOf([&] { parseLabels(cut, "cut.TextGrid", LabelFormat::kAuto); }),
            "cut.TextGrid:44: the file ends where an interval's xmin should be; the file is truncated");
  EXPECT_EQ(errorOf([] { parseLabels("0 2500000 sil\n2500000 33", "cut.lab", LabelFormat::kHtkLab); }),
            "cut.lab:2: an HTK label line is 'start end label'; this one has 2 field(s) (a truncated file?)");
  std::string json = errorOf([] {
    parseLabels("{\"mouthCues\": [{\"start\": 0.0, \"end\": 0.25, \"val", "cut.json",
                LabelFormat::kRhubarbJson);
  });
  EXPECT_EQ(json.rfind("cut.json: this is not valid JSON (", 0), 0u) << json;
  EXPECT_EQ(
      errorOf([] { parseLabels("separator ;\nnfields 1\n", "cut.segs", LabelFormat::kFestivalSegs); }),
      "cut.segs: no line '#' ends the xlabel header; this is not a Festival .segs file, or it is truncated");
}

TEST(LabelFormatErrors, InvalidUtf8NamesTheLine) {
  EXPECT_EQ(
      errorOf([] { parseLabels("0 1000000 hh\n1000000 2000000 \xC3\x28\n", "bad.lab", LabelFormat::kAuto); }),
      "bad.lab:2: the text is not valid UTF-8 (byte 29); save the file as UTF-8");
}

TEST(LabelFormatErrors, EmptyFile) {
  EXPECT_EQ(errorOf([] { parseLabels("", "empty.lab", LabelFormat::kAuto); }),
            "empty.lab: the label file has no phone or viseme labels (is it empty, or the wrong format?)");
}

TEST(LabelFormatErrors, PollyMarkOfUnknownType) {
  EXPECT_EQ(
      errorOf([] {
        parseLabels("{\"time\":0,\"type\":\"phoneme\",\"value\":\"p\"}\n", "x.marks",
                    LabelFormat::kPollyMarks);
      }),
      "x.marks:1: the speech mark type \"phoneme\" is not one of Polly's (viseme, word, sentence, ssml)");
}

TEST(LabelFormatErrors, AGigabyteFileIsRefusedUnread) {
  gchar* dir = g_dir_make_tmp("speechalign-XXXXXX", nullptr);
  ASSERT_NE(dir, nullptr);
  std::string path = std::string(dir) + "/huge.lab";
  {
    std::ofstream f(path, std::ios::binary);
    f << "0 1000000 hh\n";
  }
  // A sparse 1 GiB file: no disk used, and nothing must read it.
  ASSERT_EQ(truncate(path.c_str(), int64_t{1} << 30), 0);
  EXPECT_EQ(
      errorOf([&] { readLabelFile(path, LabelFormat::kAuto); }),
      path +
          ": the label file is 1073741824 bytes; label files over 64 MiB are refused (is this the audio "
          "rather than its labels?)");
  g_remove(path.c_str());
  g_rmdir(dir);
  g_free(dir);
}

TEST(LabelFormatErrors, MissingFile) {
  EXPECT_EQ(errorOf([] { readLabelFile("/nonexistent/x.lab", LabelFormat::kAuto); }),
            "/nonexistent/x.lab: the label file cannot be opened (No such file or directory); check "
            "labels-location");
}

}  // namespace
}  // namespace miketalk
