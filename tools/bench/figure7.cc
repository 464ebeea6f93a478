// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench figure7 OUT.png`: the paper's Figure 7 from the real morph
// code. Rows: A forward warps of I0, B forward warps of I1, C the
// three-case blend with its holes (painted magenta here only), D after
// scanline filling and the median. Mouth crop, several alphas.
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_args.h"
#include "common/error.h"
#include "morph/pair_morph.h"

namespace miketalk::bench {

namespace {

const cv::Scalar kHole(255, 0, 255);  // magenta: absent from the face's colours, easy to see
const std::vector<double> kFigureAlphas{0.0, 0.2, 0.4, 0.6, 0.8, 1.0};

cv::Mat tile(const cv::Mat& img, const cv::Mat& holes, cv::Rect crop, int scale) {
  cv::Mat t = img(crop).clone();
  if (!holes.empty()) t.setTo(kHole, holes(crop));
  cv::resize(t, t, cv::Size(), scale, scale, cv::INTER_NEAREST);  // nearest: holes stay single pixels
  return t;
}

}  // namespace

int figure7(const Args& args) {
  if (args.positional.size() != 1)
    throw Error("figure7 takes one output file: miketalk-bench figure7 OUT.png");
  const std::string path = args.positional[0];
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModel(args, truth);
  const int i = model->visemeIndex(args.from), j = model->visemeIndex(args.to);
  if (i < 0) throw Error("The model has no such viseme.", "--from " + args.from);
  if (j < 0) throw Error("The model has no such viseme.", "--to " + args.to);
  cv::Mat c0, c1;
  model->flow(i, j, c0);
  model->flow(j, i, c1);
  morph::MorphPair pair;
  pair.prepare(model->image(i), model->image(j), c0, c1, args.options);
  morph::MorphRenderer renderer;

  const cv::Rect crop = truth->mouthBox();
  const int scale = args.scale;
  const int tw = crop.width * scale, th = crop.height * scale, gap = 4, left = 36, top = 30;
  const int cols = int(kFigureAlphas.size());
  cv::Mat sheet(top + 4 * (th + gap), left + cols * (tw + gap), CV_8UC3, cv::Scalar::all(255));
  const char* rows[4] = {"A", "B", "C", "D"};
  for (int r = 0; r < 4; ++r)
    cv::putText(sheet, rows[r], {8, top + r * (th + gap) + th / 2 + 8}, cv::FONT_HERSHEY_SIMPLEX, 0.8,
                cv::Scalar::all(0), 2);
  cv::Mat out;
  morph::MorphStages st;
  for (int c = 0; c < cols; ++c) {
    const double alpha = kFigureAlphas[size_t(c)];
    renderer.render(pair, alpha, out);
    renderer.stages(pair, st);
    const int x = left + c * (tw + gap);
    char label[32];
    std::snprintf(label, sizeof label, "alpha %.1f", alpha);
    cv::putText(sheet, label, {x + 4, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar::all(0), 1);
    const cv::Mat tiles[4] = {tile(st.warp0, st.hole0, crop, scale), tile(st.warp1, st.hole1, crop, scale),
                              tile(st.blended, st.holes, crop, scale), tile(out, cv::Mat(), crop, scale)};
    for (int r = 0; r < 4; ++r) tiles[r].copyTo(sheet(cv::Rect(x, top + r * (th + gap), tw, th)));
  }
  if (!cv::imwrite(path, sheet, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw Error("Could not write the picture; check the directory exists and is writable.", path);
  std::printf("%s: '%s' -> '%s', %s flows, %s, crop %dx%d at (%d, %d)\n", path.c_str(), args.from.c_str(),
              args.to.c_str(), args.flows.c_str(), optionsText(args.options).c_str(), crop.width, crop.height,
              crop.x, crop.y);
  return 0;
}

}  // namespace miketalk::bench
