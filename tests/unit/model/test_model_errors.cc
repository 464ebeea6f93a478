// SPDX-License-Identifier: LGPL-2.1-or-later
// Bad input (issue 2, section 6): each damage to a model or to the builder's
// inputs gives a miketalk::Error naming the file and the problem, from the
// loader, from verifyModel and from the builder alike.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <glib/gstdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <future>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "flow/flow_metrics.h"
#include "model/flow_database.h"
#include "model/loaded_face_model.h"
#include "model/manifest.h"
#include "model_fixture.h"

using namespace miketalk;
using testing_model::readText;
using testing_model::TempModel;
using testing_model::writeText;

namespace {

std::string loadError(const std::string& dir) {
  try {
    FaceModel::load(dir);
  } catch (const Error& e) {
    return e.describe();
  }
  return "(no error)";
}

std::string verifyError(const std::string& dir) {
  try {
    verifyModel(dir);
  } catch (const Error& e) {
    return e.describe();
  }
  return "(no error)";
}

// The loader and verify must agree on every damage the loader sees.
void expectBoth(const std::string& dir, const std::string& message) {
  EXPECT_EQ(loadError(dir), message);
  EXPECT_EQ(verifyError(dir), message);
}

std::string buildError(TempModel& t) {
  try {
    t.build();
  } catch (const Error& e) {
    return e.describe();
  }
  return "(no error)";
}

std::vector<uint8_t> png(const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  cv::imencode(".png", image, bytes);
  return bytes;
}

void flipByte(const std::string& path, size_t offset) {
  std::string bytes = readText(path);
  ASSERT_LT(offset, bytes.size());
  bytes[offset] = char(bytes[offset] ^ 0x10);
  writeText(path, bytes);
}

}  // namespace

TEST(ModelErrors, IntactModelLoadsAndVerifies) {
  TempModel t;
  t.build();
  EXPECT_EQ(loadError(t.dir), "(no error)");
  EXPECT_EQ(verifyError(t.dir), "(no error)");
}

TEST(ModelErrors, MissingDirectory) {
  EXPECT_EQ(loadError("/nonexistent/model"),
            "/nonexistent/model/manifest.ini: the model manifest is missing; check the path; point at a "
            "directory made by miketalk-model build");
}

namespace {

// Loads and verifies `dir` in a thread and returns both errors. A loader
// that blocks on a FIFO must make the test fail, not hang: after a generous
// wait (a guard against a regression, not a timing assertion) the FIFO's
// write end is opened and closed, which ends the blocked open or read, and
// the test fails.
std::pair<std::string, std::string> errorsWithoutHanging(const std::string& dir, const std::string& fifo) {
  auto both =
      std::async(std::launch::async, [dir] { return std::make_pair(loadError(dir), verifyError(dir)); });
  if (both.wait_for(std::chrono::seconds(120)) != std::future_status::ready) {
    ADD_FAILURE() << "the loader blocked on the FIFO " << fifo;
    while (both.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      const int fd = open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) close(fd);
    }
  }
  return both.get();
}

// Replaces model file `name` by a FIFO and expects both loader and verify to
// refuse it with `message` (after the path).
void expectFifoRefused(const std::string& name, const std::string& what) {
  TempModel t;
  t.build();
  const std::string path = t.file(name);
  ASSERT_EQ(g_unlink(path.c_str()), 0);
  ASSERT_EQ(mkfifo(path.c_str(), 0644), 0);
  const std::string expected =
      path + ": the " + what +
      " is a FIFO, not a regular file; model files must be plain files (copy the data "
      "into one)";
  auto [load, verify] = errorsWithoutHanging(t.dir, path);
  EXPECT_EQ(load, expected);
  EXPECT_EQ(verify, expected);
}

}  // namespace

TEST(ModelErrors, FifoAsFlowDatabaseIsRefusedNotWaitedOn) {
  expectFifoRefused("flows.mtfdb", "flow database");
}

TEST(ModelErrors, FifoAsVisemeImageIsRefusedNotWaitedOn) {
  expectFifoRefused("01-b.png", "viseme image of 'b'");
}

TEST(ModelErrors, FifoAsPhoneMapIsRefusedNotWaitedOn) { expectFifoRefused("test.phonemap", "phone map"); }

TEST(ModelErrors, FifoAsManifestIsRefusedNotWaitedOn) {
  TempModel t;
  t.build();
  ASSERT_EQ(g_unlink(t.manifest().c_str()), 0);
  ASSERT_EQ(mkfifo(t.manifest().c_str(), 0644), 0);
  const std::string expected =
      t.manifest() +
      ": the model manifest is a FIFO, not a regular file; model files must be plain "
      "files (copy the data into one); point at a directory made by miketalk-model build";
  auto [load, verify] = errorsWithoutHanging(t.dir, t.manifest());
  EXPECT_EQ(load, expected);
  EXPECT_EQ(verify, expected);
}

TEST(ModelErrors, ManifestLinkedToDevZeroIsRefusedNotReadForever) {
  TempModel t;
  t.build();
  ASSERT_EQ(g_unlink(t.manifest().c_str()), 0);
  ASSERT_EQ(symlink("/dev/zero", t.manifest().c_str()), 0);
  expectBoth(t.dir,
             t.manifest() +
                 ": the model manifest is a character device, not a regular file; model files must be "
                 "plain files (copy the data into one); point at a directory made by miketalk-model build");
}

TEST(ModelErrors, OversizedModelFileIsRefusedBeforeItIsRead) {
  TempModel t;
  t.build();
  // A phone map of 1 MiB + 1 byte: its bound is 1 MiB.
  writeText(t.file("test.phonemap"), std::string((1u << 20) + 1, ';'));
  expectBoth(t.dir,
             t.file("test.phonemap") +
                 ": the phone map is 1048577 bytes, larger than the 1048576 bytes such a file may have");
}

TEST(ModelErrors, MissingImage) {
  TempModel t;
  t.build();
  g_unlink(t.file("01-b.png").c_str());
  expectBoth(t.dir, t.file("01-b.png") + ": the viseme image of 'b' is missing; check the path");
}

TEST(ModelErrors, UnreadableImage) {
  TempModel t;
  t.build();
  t.replaceImage(1, std::vector<uint8_t>{'n', 'o', 't', ' ', 'a', ' ', 'p', 'n', 'g'});
  expectBoth(t.dir, t.file("01-b.png") + ": is not a PNG image; viseme images must be PNG files");
}

TEST(ModelErrors, ImageChangedAfterBuild) {
  TempModel t;
  t.build();
  const std::string sha = t.getManifest("sha256", "images").substr(65, 12);
  const std::vector<uint8_t> other = png(testing_model::texturedFace(cv::Size(96, 64), 1.0, 99));
  writeText(t.file("01-b.png"), std::string(other.begin(), other.end()));
  expectBoth(t.dir, t.file("01-b.png") + ": viseme image of 'b' fails its SHA-256 check (the manifest says " +
                        sha + "..., the file has " + sha256Hex(other).substr(0, 12) +
                        "...); the file was changed after the model was built: rebuild the model");
}

TEST(ModelErrors, ImageOfAnotherSize) {
  TempModel t;
  t.build();
  t.replaceImage(1, png(testing_model::texturedFace(cv::Size(48, 32), 0.0)));
  expectBoth(t.dir,
             t.file("01-b.png") +
                 ": viseme image of 'b' is 48x32 but the manifest says 96x64; every viseme image must have "
                 "the model's size");
}

TEST(ModelErrors, PhoneMapNeedsAVisemeTheModelLacks) {
  TempModel t;
  t.build();
  const std::string map = std::string(testing_model::kPhoneMap) + "z=c\n";
  std::string with_c = map;
  with_c.replace(with_c.find("visemes=a;b;#"), 13, "visemes=a;b;c;#");
  writeText(t.file("test.phonemap"), with_c);
  const std::vector<uint8_t> bytes(with_c.begin(), with_c.end());
  t.setManifest("sha256", "phone-map", sha256Hex(bytes));
  expectBoth(t.dir,
             t.manifest() +
                 ": the model lacks viseme(s) 'c' that its phone map test.phonemap uses; add an image for "
                 "each and rebuild the model");
}

TEST(ModelErrors, TruncatedFlowDatabase) {
  TempModel t;
  t.build();
  const std::string db = readText(t.file("flows.mtfdb"));
  writeText(t.file("flows.mtfdb"), db.substr(0, db.size() / 2));
  expectBoth(t.dir, t.file("flows.mtfdb") + ": flow database is truncated: its header says " +
                        std::to_string(db.size()) + " bytes, the file has " + std::to_string(db.size() / 2) +
                        "; rebuild the model with miketalk-model build");
  writeText(t.file("flows.mtfdb"), db.substr(0, 100));
  expectBoth(t.dir,
             t.file("flows.mtfdb") +
                 ": flow database is truncated: the file has 100 bytes, less than its 128-byte header; "
                 "rebuild the model with miketalk-model build");
}

TEST(ModelErrors, BitFlipInAFlowIsCaughtWhenThatFlowIsUsed) {
  TempModel t;
  t.build();
  size_t offset = 0;
  {
    auto model = LoadedFaceModel::open(t.dir);
    offset = size_t(model->flowDatabase().entry(0, 1).offset) + 10;
  }
  flipByte(t.file("flows.mtfdb"), offset);
  const std::string message = t.file("flows.mtfdb") +
                              ": flow database is corrupt: the flow from 'a' to 'b' fails its SHA-256 check; "
                              "rebuild the model with miketalk-model build";
  // Loading stays lazy: the damaged flow is found when it is decoded.
  auto model = FaceModel::load(t.dir);
  cv::Mat flow;
  EXPECT_NO_THROW(model->flow(1, 0, flow));
  try {
    model->flow(0, 1, flow);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(), message);
  }
  EXPECT_EQ(verifyError(t.dir), message);
}

TEST(ModelErrors, BitFlipInTheIndex) {
  TempModel t;
  t.build();
  flipByte(t.file("flows.mtfdb"), kFlowDatabaseHeaderSize + kFlowDatabaseEntrySize + 9);
  expectBoth(t.dir,
             t.file("flows.mtfdb") +
                 ": flow database header or index is corrupt (SHA-256 mismatch); rebuild the model with "
                 "miketalk-model build");
}

TEST(ModelErrors, BitFlipOutsideEveryFlowIsCaughtByVerify) {
  TempModel t;
  t.build();
  const std::string sha = t.getManifest("sha256", "flow-database");
  flipByte(t.file("flows.mtfdb"), 100);  // reserved header bytes: no flow covers them
  EXPECT_EQ(loadError(t.dir), "(no error)");
  const std::string actual = sha256OfFile(t.file("flows.mtfdb"), "flow database");
  EXPECT_EQ(verifyError(t.dir), t.file("flows.mtfdb") +
                                    ": flow database fails its SHA-256 check (the manifest says " +
                                    sha.substr(0, 12) + "..., the file has " + actual.substr(0, 12) +
                                    "...); rebuild the model with miketalk-model build");
}

// A header that claims more flows than the file can hold is refused before
// anything is allocated for them.
TEST(ModelErrors, FlowDatabaseClaimingAbsurdCounts) {
  TempModel t;
  t.build();
  std::string db = readText(t.file("flows.mtfdb"));
  db[32] = db[33] = db[34] = char(0xff);  // flow count ~ 2^24
  writeText(t.file("flows.mtfdb"), db);
  expectBoth(t.dir,
             t.file("flows.mtfdb") +
                 ": flow database header has an impossible layout (header, index or data offsets disagree "
                 "with the file); rebuild the model with miketalk-model build");
}

TEST(ModelErrors, ManifestWithAbsurdDimensions) {
  TempModel t;
  t.build();
  t.setManifest("model", "width", "100000");
  expectBoth(t.dir,
             t.manifest() + ": manifest [model] width is '100000'; it must be an even number from 2 to 4096");
  t.setManifest("model", "width", "95");
  expectBoth(t.dir,
             t.manifest() + ": manifest image size 95x64 is odd; it must be an even number from 2 to 4096");
  t.setManifest("model", "width", "-96");
  expectBoth(t.dir,
             t.manifest() + ": manifest [model] width is '-96'; it must be an even number from 2 to 4096");
}

TEST(ModelErrors, ManifestWithAbsurdCounts) {
  TempModel t;
  t.build();
  std::string many;
  for (int k = 0; k < 100000; ++k) many += "v" + std::to_string(k) + ";";
  t.setManifest("model", "visemes", many);
  expectBoth(t.dir, t.manifest() + ": manifest names 100000 visemes; a model has from 2 to 64");
  t.setManifest("model", "visemes", "a;b;#;c");
  expectBoth(t.dir, t.manifest() + ": manifest [model] images names 3 files for 4 visemes");
  t.setManifest("model", "visemes", "a;b;#");
  t.setManifest("flows", "max-displacement-01", "1;5;2");  // C_bb is the zero flow
  expectBoth(t.dir, t.manifest() +
                        ": manifest [flows] max-displacement-01 value '5' is not a displacement in pixels");
}

TEST(ModelErrors, ManifestDisagreesWithTheFlowDatabase) {
  TempModel t;
  t.build();
  t.setManifest("flows", "scale", "4");
  expectBoth(t.dir,
             t.file("flows.mtfdb") +
                 ": flow database is for 96x64 images at scale 1 but the manifest says 96x64 at scale 4; "
                 "rebuild the model with miketalk-model build");
}

TEST(ModelErrors, PathsThatLeaveTheModelDirectory) {
  TempModel t;
  t.build();
  const std::string images = t.getManifest("model", "images");
  t.setManifest("model", "images", "00-a.png;../src/in-1.png;02-x23.png");
  expectBoth(
      t.dir,
      t.manifest() +
          ": file name '../src/in-1.png' is not a plain file name; model files must lie directly in the "
          "model directory");
  t.setManifest("model", "images", images);
  t.setManifest("model", "flow-database", "/etc/hostname");
  expectBoth(t.dir,
             t.manifest() +
                 ": file name '/etc/hostname' is an absolute path; model files must be named relative to the "
                 "model directory");
  t.setManifest("model", "flow-database", "..");
  expectBoth(t.dir,
             t.manifest() +
                 ": file name '..' is not a plain file name; model files must lie directly in the model "
                 "directory");
  t.setManifest("model", "flow-database", "flows.mtfdb");
  // A symlink to an identical file outside: the checksum would pass, the path must not.
  const std::string outside = t.root + "/outside.png";
  writeText(outside, readText(t.file("01-b.png")));
  g_unlink(t.file("01-b.png").c_str());
  ASSERT_EQ(symlink(outside.c_str(), t.file("01-b.png").c_str()), 0);
  char* real = realpath(outside.c_str(), nullptr);
  const std::string real_outside = real;
  free(real);
  expectBoth(t.dir, t.manifest() + ": file '01-b.png' resolves to " + real_outside +
                        ", outside the model directory; copy the file into the model instead of linking it");
}

TEST(ModelErrors, BuilderRejectsAMissingImage) {
  TempModel t;
  g_unlink(t.images[1].path.c_str());
  EXPECT_EQ(buildError(t), t.images[1].path + ": the viseme image of 'b' is missing; check the path");
  EXPECT_FALSE(g_file_test(t.dir.c_str(), G_FILE_TEST_EXISTS));  // nothing written
}

TEST(ModelErrors, BuilderRejectsAnUnreadableImage) {
  TempModel t;
  writeText(t.images[1].path, "garbage");
  EXPECT_EQ(buildError(t),
            t.images[1].path +
                ": cannot decode the viseme image of 'b'; give a PNG (or another image OpenCV reads)");
}

TEST(ModelErrors, BuilderRejectsImagesOfDifferentSizes) {
  TempModel t;
  cv::imwrite(t.images[2].path, testing_model::texturedFace(cv::Size(48, 32), 0.0));
  EXPECT_EQ(buildError(t),
            t.images[2].path +
                ": viseme image of '#' is 48x32 but that of 'a' is 96x64; every viseme image must have "
                "one size");
}

TEST(ModelErrors, BuilderRejectsAVisemeThePhoneMapNeeds) {
  TempModel t;
  t.images.pop_back();
  EXPECT_EQ(buildError(t),
            t.phone_map + ": no image for viseme(s) '#' that the phone map uses; add an image for each");
}

TEST(ModelErrors, BuilderRejectsOddSizes) {
  TempModel t;
  for (auto& in : t.images) cv::imwrite(in.path, testing_model::texturedFace(cv::Size(95, 64), 0.0));
  EXPECT_EQ(buildError(t),
            t.images[0].path +
                ": viseme images are 95x64; a model's images need even sides of at most 4096 px, "
                "divisible by the flow scale 1");
}

TEST(ModelErrors, VerifyChecksMaxDisplacementAgainstTheFlows) {
  TempModel t;
  t.build();
  // Every value zeroed: the model still loads (the loader trusts the
  // manifest it checksums the other files with), but verify must say so.
  for (const char* row : {"max-displacement-00", "max-displacement-01", "max-displacement-02"})
    t.setManifest("flows", row, "0.000;0.000;0.000");
  EXPECT_EQ(loadError(t.dir), "(no error)");
  cv::Mat flow;
  FaceModel::load(t.dir)->flow(0, 1, flow);
  char moves[32];
  std::snprintf(moves, sizeof moves, "%.3f", maxDisplacement(flow));
  ASSERT_STRNE(moves, "0.000");
  EXPECT_EQ(verifyError(t.dir),
            t.manifest() + ": manifest [flows] max-displacement of a > b is 0.000 px but the flow moves " +
                moves +
                " px; the manifest was edited or belongs to other flows: rebuild the model "
                "with miketalk-model build");
}
