// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench head-motion`: the expression compositor's head motion (a
// similarity warp of the head over the model's background) against the
// synthetic subject rendered with its head truly moved
// (synth::SyntheticFace::renderMovedHead), at the largest rotation and
// translation the behaviour allows (docs/living-face.md, "Head motion against
// the truth"). PSNR over the whole frame, the head and its edge, beside the
// unmoved frame against the same truth.
#include <cstdio>

#include "bench_args.h"
#include "bench_model.h"
#include "common/error.h"
#include "morph/expression_quality.h"

namespace miketalk::bench {

int headMotion(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openBuiltModel(args, truth);  // the head mask and background live in a built model
  const auto cases = morph::headMotionQuality(model, truth->face());
  std::printf("head motion against the truth (%s, %dx%d): PSNR dB, compositor / unmoved frame\n",
              model->directory().c_str(), model->size().width, model->size().height);
  std::printf("%-5s %-40s %7s %15s %15s %7s %6s\n", "mouth", "motion", "frame", "head", "edge", "head px",
              "edge px");
  for (const auto& c : cases)
    std::printf("%-5s %-40s %7.2f %7.2f /%6.2f %7.2f /%6.2f %7d %6d\n", c.mouth.c_str(), c.motion.c_str(),
                c.psnr_frame, c.psnr_head, c.psnr_head_still, c.psnr_edge, c.psnr_edge_still, c.head_pixels,
                c.edge_pixels);
  return 0;
}

}  // namespace miketalk::bench
