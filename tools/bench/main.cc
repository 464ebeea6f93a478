// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-bench: the morph's speed against a cross-dissolve, its quality
// against the synthetic subject's truth, and the Figure-7 picture
// (docs/morph.md).
#include <cstdio>
#include <cstring>
#include <string>

#include <opencv2/core/utility.hpp>

#include "bench_args.h"
#include "common/data_dir.h"
#include "common/error.h"

namespace {

const char kUsage[] =
    "usage: miketalk-bench COMMAND [OPTIONS]\n"
    "  morph [--json]                 ms per frame of the morph and of a cross-dissolve, 1 thread and all "
    "cores\n"
    "  quality [--json] [--pairs N] [--worst N]   (--pairs: N pairs spread over all; also for morph)\n"
    "                                 PSNR/SSIM of the morph and of a cross-dissolve against the true "
    "in-betweens\n"
    "  shutter [--pairs N]            the shutter's blurred frame and the sharp morph against the true "
    "exposure\n"
    "  figure7 OUT.png [--from V] [--to V] [--scale N]\n"
    "                                 the paper's Figure 7 (forward warps, raw morph, filled and medianed)\n"
    "  multiway [--json] [--blends N] [--worst N] [--seed N] [--weight-floor F] [--occlusion PX]\n"
    "                                 N random blends of 3 and of 4 visemes (default 200 each): mouth-box "
    "PSNR/SSIM of\n"
    "                                 the multi-way morph, a cross-dissolve and the best 2-way morph against "
    "the truth\n"
    "  multiway-references [--blends N]   the same blends with every viseme as the reference: each rule, "
    "the best\n"
    "                                 reference of each blend, and each viseme's cost as the reference\n"
    "  multiway-figure OUT.png [--scale N]   truth, multi-way, best 2-way and dissolve of a few blends\n"
    "  expressions [--json]           ms per frame of the expression compositor beside the mouth morph,\n"
    "                                 and its PSNR against the synthetic subject's truth (docs/morph.md)\n"
    "  expressions-strip OUT.png      a blink, a brow raise and a nod, frame by frame\n"
    "  head-motion                    the head's motion warp against the subject with its head truly moved\n"
    "  living-face                    ms per frame of the living face over 600 frames as vismorph makes them,\n"
    "                                 the compositor's fast path beside its plain path (same bytes, checked)\n"
    "options for all:\n"
    "  --flows model|truth            a built model's optical flow (default) or the synthetic subject's true "
    "flow\n"
    "  --model DIR                    the model (default: the default model)\n"
    "  --median noise|full|none       where the 3x3 median applies (default noise)\n"
    "  --collisions largest|last      forward-warp collision rule (default largest)\n"
    "  --disagreement N               grey levels for the noise median's disagreement test (default 24)\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  try {
    const miketalk::bench::Args args = miketalk::bench::parseArgs(argc, argv, 2);
    if (command == "morph") return miketalk::bench::morphSpeed(args);
    if (command == "quality") return miketalk::bench::quality(args);
    if (command == "figure7") return miketalk::bench::figure7(args);
    if (command == "multiway") return miketalk::bench::multiway(args);
    if (command == "multiway-references") return miketalk::bench::multiwayReferences(args);
    if (command == "multiway-figure") return miketalk::bench::multiwayFigure(args);
    if (command == "shutter") return miketalk::bench::shutterQuality(args);
    if (command == "expressions") return miketalk::bench::expressions(args);
    if (command == "expressions-strip") return miketalk::bench::expressionsStrip(args);
    if (command == "head-motion") return miketalk::bench::headMotion(args);
    if (command == "living-face") return miketalk::bench::livingFace(args);
    std::fprintf(stderr, "miketalk-bench: unknown command '%s'\n%s", command.c_str(), kUsage);
    return 2;
  } catch (const miketalk::Error& e) {
    std::fprintf(stderr, "miketalk-bench: %s\n", e.describe().c_str());
    return 1;
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "miketalk-bench: OpenCV: %s\n", e.what());
    return 1;
  }
}
