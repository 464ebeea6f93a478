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
  // Measured (worst motion per mouth): # 43.62 / 41.77 / 32.53 dB, aa 42.79 /
  // 40.83 / 32.84, oo 43.13 / 41.20 / 32.66 (frame / head / edge). Before the
  // head was warped premultiplied by the frame's own matte: # 40.18 / 41.77 /
  // 26.90, aa 29.42 / 26.03 / 23.26, oo 30.96 / 27.77 / 23.27, the open
  // mouths' chin cut off at the rest pose's head mask (docs/living-face.md).
  const std::map<std::string, Floor> floor = {
      {"#", {42.6, 40.7, 31.5}}, {"aa", {41.7, 39.8, 31.8}}, {"oo", {42.1, 40.2, 31.6}}};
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
    // With every mouth, open ones too, the warp is what brings the frame
    // near the truth: far better than the unmoved frame, and at a small
    // sway still better (with the chin cut off, `aa` was 6 dB worse).
    if (std::abs(c.face.head_angle_deg) >= 1 || std::abs(c.face.head_dx_px) >= 1 ||
        std::abs(c.face.head_dy_px) >= 1) {
      EXPECT_GE(c.psnr_head, c.psnr_head_still + 15) << c.mouth << " / " << c.motion;
      EXPECT_GE(c.psnr_edge, c.psnr_edge_still + 10) << c.mouth << " / " << c.motion;
    } else {
      EXPECT_GE(c.psnr_head, c.psnr_head_still + 8) << c.mouth << " / " << c.motion;
      EXPECT_GE(c.psnr_edge, c.psnr_edge_still + 5) << c.mouth << " / " << c.motion;
    }
  }
  // The cases reach the behaviour's bounds: 2 degrees, 1.5% of the height.
  EXPECT_DOUBLE_EQ(largest_angle, face::HeadMotion::kMaxAngleDeg);
  EXPECT_NEAR(largest_shift, face::HeadMotion::kMaxShift * model->size().height, 1e-9);
}
