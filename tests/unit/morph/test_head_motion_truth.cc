// SPDX-License-Identifier: LGPL-2.1-or-later
// Head motion against its ground truth (issue 11): the expression
// compositor's similarity warp of the default model's head over its
// background, against the synthetic subject rendered with its head truly
// moved, at the largest rotation and translation face::HeadMotion allows.
// Floors about 1 dB below `miketalk-bench head-motion` (docs/living-face.md,
// "Head motion against the truth").
#include <gtest/gtest.h>

#include <map>

#include "common/data_dir.h"
#include "face/head_motion.h"
#include "morph/expression_quality.h"

using namespace miketalk;

TEST(HeadMotionTruth, CompositorMatchesTheTrulyMovedHead) {
  const auto model = FaceModel::load(defaultModelDir());
  const synth::SyntheticFace face(model->size());
  const auto cases = morph::headMotionQuality(model, face);
  ASSERT_EQ(cases.size(), 3u * 6u);
  struct Floor {
    double frame, head, edge;
  };
  // Measured (worst motion per mouth): # 40.18 / 41.77 / 26.90 dB, aa 29.42 /
  // 26.03 / 23.26, oo 30.96 / 27.77 / 23.27 (frame / head / edge). The open
  // mouths are low because the model's head mask is the rest pose's matte:
  // the dropped chin lies outside it and the compositor puts the background
  // there (docs/living-face.md).
  const std::map<std::string, Floor> floor = {
      {"#", {39.2, 40.7, 25.9}}, {"aa", {28.4, 25.0, 22.2}}, {"oo", {29.9, 26.7, 22.2}}};
  double largest_angle = 0, largest_shift = 0;
  for (const auto& c : cases) {
    ASSERT_TRUE(floor.count(c.mouth)) << c.mouth;
    const Floor& f = floor.at(c.mouth);
    EXPECT_GE(c.psnr_frame, f.frame) << c.mouth << " / " << c.motion;
    EXPECT_GE(c.psnr_head, f.head) << c.mouth << " / " << c.motion;
    EXPECT_GE(c.psnr_edge, f.edge) << c.mouth << " / " << c.motion;
    EXPECT_GT(c.head_pixels, 60000) << c.mouth << " / " << c.motion;
    EXPECT_GT(c.edge_pixels, 6000) << c.mouth << " / " << c.motion;
    largest_angle = std::max(largest_angle, std::abs(c.face.head_angle_deg));
    largest_shift = std::max(largest_shift, std::hypot(c.face.head_dx_px, c.face.head_dy_px));
    // With the rest mouth (the mask is its matte), the warp is what brings
    // the frame near the truth: far better than the unmoved frame.
    if (c.mouth == "#" && (std::abs(c.face.head_angle_deg) >= 1 || std::abs(c.face.head_dx_px) >= 1 ||
                           std::abs(c.face.head_dy_px) >= 1)) {
      EXPECT_GE(c.psnr_head, c.psnr_head_still + 15) << c.motion;
      EXPECT_GE(c.psnr_edge, c.psnr_edge_still + 10) << c.motion;
    }
  }
  // The cases reach the behaviour's bounds: 2 degrees, 1.5% of the height.
  EXPECT_DOUBLE_EQ(largest_angle, face::HeadMotion::kMaxAngleDeg);
  EXPECT_NEAR(largest_shift, face::HeadMotion::kMaxShift * model->size().height, 1e-9);
}
