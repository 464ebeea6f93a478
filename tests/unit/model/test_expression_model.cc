// SPDX-License-Identifier: LGPL-2.1-or-later
// Expression layers in the face model (docs/model-format.md, "Expression
// layers"): the builder takes them from a folder, the loader and verify check
// them, a model without them is written and renders exactly as before, and
// every bad input gives its exact message.
#include <gtest/gtest.h>

#include <glib/gstdio.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "model/loaded_face_model.h"
#include "model_fixture.h"
#include "morph/morpher.h"

using namespace miketalk;
using testing_model::readText;
using testing_model::TempModel;
using testing_model::texturedFace;
using testing_model::writeText;

namespace {

// The fixture's rest viseme '#' (jaw 8) with the region `box` moved down by
// up to `shift` px (a smooth bump): an expression confined to the upper half,
// where the fixture's visemes do not move.
cv::Mat expressionImage(cv::Rect box, double shift) {
  const cv::Mat rest = texturedFace({96, 64}, 8.0);
  cv::Mat mapx(rest.size(), CV_32F), mapy(rest.size(), CV_32F);
  for (int y = 0; y < rest.rows; ++y)
    for (int x = 0; x < rest.cols; ++x) {
      const double u = (x - (box.x + box.width / 2.0)) / (box.width / 2.0);
      const double v = (y - (box.y + box.height / 2.0)) / (box.height / 2.0);
      const double w = std::max(0.0, 1 - u * u) * std::max(0.0, 1 - v * v);
      mapx.at<float>(y, x) = float(x);
      mapy.at<float>(y, x) = float(y - shift * w * w);
    }
  cv::Mat out;
  cv::remap(rest, out, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

cv::Mat boxMask(cv::Rect box) {
  cv::Mat m(64, 96, CV_8U, cv::Scalar(0));
  m(box).setTo(255);
  return m;
}

const cv::Rect kBlinkBox(14, 4, 28, 14), kBrowBox(54, 4, 28, 14);

// blink and brow with their masks in root/expr.
std::string writeFolder(const TempModel& t) {
  const std::string dir = t.root + "/expr";
  testing_model::fs::create_directories(dir);
  cv::imwrite(dir + "/blink.png", expressionImage(kBlinkBox, 2.5));
  cv::imwrite(dir + "/blink-mask.png", boxMask(kBlinkBox));
  cv::imwrite(dir + "/brow.png", expressionImage(kBrowBox, -2.0));
  cv::imwrite(dir + "/brow-mask.png", boxMask(kBrowBox));
  return dir;
}

BuildSummary buildWith(TempModel& t, const std::string& folder, std::vector<std::string>* warnings = nullptr,
                       const std::string& out = {}) {
  BuildSettings s;
  s.threads = 2;
  s.expressions_dir = folder;
  s.warning = [warnings](const std::string& w) {
    if (warnings) warnings->push_back(w);
  };
  return buildModel(t.images, t.phone_map, {}, s, out.empty() ? t.dir : out);
}

std::string buildError(TempModel& t, const std::string& folder) {
  try {
    buildWith(t, folder);
  } catch (const Error& e) {
    return e.describe();
  }
  return "(no error)";
}

std::string loadError(const std::string& dir) {
  try {
    FaceModel::load(dir);
  } catch (const Error& e) {
    return e.describe();
  }
  return "(no error)";
}

std::string bytesOf(const std::string& path) { return readText(path); }

}  // namespace

TEST(ExpressionModel, BuildLoadVerify) {
  TempModel t;
  const BuildSummary s = buildWith(t, writeFolder(t));
  EXPECT_EQ(s.expressions, 2u);
  EXPECT_FALSE(s.head_mask);
  auto m = LoadedFaceModel::open(t.dir);
  EXPECT_EQ(m->manifest().version, 2);
  const ExpressionLayers& x = m->expressions();
  EXPECT_EQ(x.rest_viseme, m->visemeIndex("#"));
  ASSERT_EQ(x.layers.size(), 2u);
  EXPECT_EQ(x.layers[0].name, "brow");  // stored in knownExpressions() order
  EXPECT_EQ(x.layers[1].name, "blink");
  EXPECT_TRUE(x.head_mask.empty());
  const ExpressionLayer* blink = x.find("blink");
  ASSERT_NE(blink, nullptr);
  EXPECT_EQ(x.find("gaze-left"), nullptr);
  EXPECT_EQ(blink->image.type(), CV_8UC3);
  EXPECT_EQ(blink->flow_from_rest.type(), CV_32FC2);
  EXPECT_EQ(blink->flow_from_rest.size(), cv::Size(96, 64));
  // The mask is the input's: it does not touch the mouth region.
  EXPECT_EQ(cv::countNonZero(blink->mask != boxMask(kBlinkBox)), 0);
  EXPECT_EQ(cv::imread(t.file("expr-blink.png")).size(), cv::Size(96, 64));
  EXPECT_NO_THROW(verifyModel(t.dir));
}

// A model without expressions is version 1 and the same bytes as before; its
// frames are the same bytes as those of the model with expressions.
TEST(ExpressionModel, WithoutExpressionsNothingChanges) {
  TempModel t;
  t.build();
  const std::string plain = readText(t.manifest());
  EXPECT_NE(plain.find("version=1\n"), std::string::npos);
  EXPECT_EQ(plain.find("[expressions]"), std::string::npos);
  auto without = FaceModel::load(t.dir);
  EXPECT_TRUE(without->expressions().empty());
  const std::string with_dir = t.root + "/with";
  buildWith(t, writeFolder(t), nullptr, with_dir);
  auto with = FaceModel::load(with_dir);
  ASSERT_FALSE(with->expressions().empty());
  for (const char* f : {"00-a.png", "01-b.png", "02-x23.png", "flows.mtfdb", "test.phonemap"})
    EXPECT_EQ(bytesOf(t.file(f)), bytesOf(with_dir + "/" + f)) << f;
  Morpher a(without), b(with);
  cv::Mat fa, fb;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (double alpha : {0.0, 0.3, 0.7}) {
        a.render(i, j, alpha, fa);
        b.render(i, j, alpha, fb);
        ASSERT_EQ(cv::countNonZero(cv::Mat(fa != fb).reshape(1)), 0) << i << " " << j << " " << alpha;
      }
}

TEST(ExpressionModel, ImageOfAnotherSize) {
  TempModel t;
  const std::string dir = writeFolder(t);
  cv::imwrite(dir + "/blink.png", cv::Mat(32, 48, CV_8UC3, cv::Scalar(90, 100, 110)));
  EXPECT_EQ(buildError(t, dir),
            dir +
                "/blink.png: expression image of 'blink' is 48x32 but the viseme images are "
                "96x64; every expression image and mask must have the visemes' size");
}

TEST(ExpressionModel, ImageWithoutMask) {
  TempModel t;
  const std::string dir = writeFolder(t);
  g_remove((dir + "/brow-mask.png").c_str());
  EXPECT_EQ(buildError(t, dir),
            dir +
                "/brow.png: expression 'brow' has its image brow.png but no mask "
                "brow-mask.png; paint the region it changes white on black and save it there");
}

TEST(ExpressionModel, MaskWithoutImage) {
  TempModel t;
  const std::string dir = writeFolder(t);
  cv::imwrite(dir + "/gaze-left-mask.png", boxMask(kBlinkBox));
  EXPECT_EQ(buildError(t, dir),
            dir +
                "/gaze-left-mask.png: expression 'gaze-left' has its mask gaze-left-mask.png "
                "but no image gaze-left.png; add the image or remove the mask");
}

TEST(ExpressionModel, HeadMaskWithoutBackground) {
  TempModel t;
  const std::string dir = writeFolder(t);
  cv::imwrite(dir + "/head-mask.png", boxMask(cv::Rect(10, 2, 76, 60)));
  EXPECT_EQ(buildError(t, dir), dir +
                                    "/head-mask.png: head-mask.png needs background.png beside it: the frame "
                                    "without the head (shoot the empty background with the same camera)");
}

// The fixture's visemes move the lower half (the jaw): a mask reaching into
// it loses the overlap, with a warning that says how many pixels.
TEST(ExpressionModel, MaskOverlappingTheMouthIsCut) {
  TempModel t;
  const std::string dir = writeFolder(t);
  const cv::Rect reaching(14, 4, 28, 50);
  cv::imwrite(dir + "/blink-mask.png", boxMask(reaching));
  std::vector<std::string> warnings;
  buildWith(t, dir, &warnings);
  auto m = FaceModel::load(t.dir);
  const cv::Mat& mask = m->expressions().find("blink")->mask;
  const int kept = cv::countNonZero(mask), removed = reaching.area() - kept;
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "expression mask of 'blink' overlaps the mouth region (where the visemes move the face "
            "by more than 0.5 px, grown by 3 px) on " +
                std::to_string(removed) +
                " pixels; they are removed from the mask, so the mouth frame keeps them (" + dir +
                "/blink-mask.png)");
  EXPECT_GT(removed, 200);
  EXPECT_GT(kept, kBlinkBox.area() / 2);
  // What is left is the upper part, where the visemes do not move.
  EXPECT_EQ(mask.at<uint8_t>(6, 20), 255);
  EXPECT_EQ(mask.at<uint8_t>(50, 28), 0);
  // The brow's mask is clear of the mouth: one warning only, for blink.
  EXPECT_EQ(cv::countNonZero(m->expressions().find("brow")->mask), kBrowBox.area());
}

TEST(ExpressionModel, LoaderChecksEveryExpressionHasItsMask) {
  TempModel t;
  buildWith(t, writeFolder(t));
  t.setManifest("expressions", "masks", "expr-brow-mask.png;");
  EXPECT_EQ(loadError(t.dir), t.manifest() +
                                  ": manifest [expressions] masks names 1 files for 2 expressions; every "
                                  "expression needs its mask");
}

TEST(ExpressionModel, LoaderChecksTheImageSize) {
  TempModel t;
  buildWith(t, writeFolder(t));
  std::vector<uint8_t> png;
  cv::imencode(".png", cv::Mat(32, 48, CV_8UC3, cv::Scalar(1, 2, 3)), png);
  writeText(t.file("expr-blink.png"), std::string(png.begin(), png.end()));
  std::string list = t.getManifest("expressions", "sha256-images");
  list.replace(65, 64, sha256Hex(png));
  t.setManifest("expressions", "sha256-images", list);
  EXPECT_EQ(loadError(t.dir), t.file("expr-blink.png") +
                                  ": expression image of 'blink' is 48x32 but the visemes are 96x64; every "
                                  "expression image and mask must have the visemes' size");
}

TEST(ExpressionModel, LoaderNeedsTheExpressionFlows) {
  TempModel t;
  buildWith(t, writeFolder(t));
  t.setManifest("expressions", "flow-database", "");
  EXPECT_EQ(loadError(t.dir),
            t.manifest() + ": a file name in the manifest is empty; name a file in the model directory");
  buildWith(t, writeFolder(t));
  g_remove(t.file("expressions.mtfdb").c_str());
  EXPECT_EQ(loadError(t.dir), t.file("expressions.mtfdb") + ": the flow database is missing; check the path");
}

TEST(ExpressionModel, VersionOneWithExpressionsIsRefused) {
  TempModel t;
  buildWith(t, writeFolder(t));
  t.setManifest("model", "version", "1");
  EXPECT_EQ(loadError(t.dir), t.manifest() +
                                  ": manifest has an [expressions] group but is version 1; expression layers "
                                  "need version 2: rebuild the model with this miketalk-model");
}

TEST(ExpressionModel, VerifyCatchesAChangedExpressionFlow) {
  TempModel t;
  buildWith(t, writeFolder(t));
  std::string db = readText(t.file("expressions.mtfdb"));
  db[db.size() - 3] = char(db[db.size() - 3] ^ 0x40);
  writeText(t.file("expressions.mtfdb"), db);
  std::string e;
  try {
    verifyModel(t.dir);
  } catch (const Error& err) {
    e = err.describe();
  }
  EXPECT_EQ(e,
            t.file("expressions.mtfdb") +
                ": flow database is corrupt: the flow from 'blink' to '#' fails its SHA-256 check; rebuild "
                "the model with miketalk-model build");
}
