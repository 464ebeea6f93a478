// SPDX-License-Identifier: LGPL-2.1-or-later
#include "contact_sheet.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/blend_renderer.h"
#include "morph/morpher.h"

namespace miketalk {
namespace {

constexpr int kPerRow = 14;
const cv::Scalar kInk(40, 40, 40), kReach(40, 40, 220);

// Where any two visemes differ, with a margin: the mouth.
cv::Rect mouthOf(const FaceModel& model) {
  cv::Mat diff = cv::Mat::zeros(model.size(), CV_8U);
  for (size_t v = 1; v < model.visemes().size(); ++v) {
    cv::Mat d, g;
    cv::absdiff(model.image(0), model.image(int(v)), d);
    cv::cvtColor(d, g, cv::COLOR_BGR2GRAY);
    diff |= g > 8;
  }
  cv::Rect r = cv::boundingRect(diff);
  r.x -= 8;
  r.y -= 8;
  r.width += 16;
  r.height += 16;
  return r & cv::Rect(cv::Point(), model.size());
}

}  // namespace

void drawContactSheet(std::shared_ptr<const FaceModel> model, const std::vector<int>& to_model,
                      const FramePlan& pairwise, const FramePlan& blended, double amount,
                      const std::string& title, const std::string& path) {
  Morpher pair(model);
  morph::BlendRenderer blender(model, &pair);
  const cv::Rect mouth = mouthOf(*model);
  const double scale = 112.0 / mouth.width;
  const cv::Size cell(112, int(mouth.height * scale + 0.5));
  const int frames = int(pairwise.frames.size());
  const int rows = (frames + kPerRow - 1) / kPerRow;
  const int label = 90, top = 40, band = 2 * (cell.height + 18) + 14;
  cv::Mat sheet(top + rows * band, label + kPerRow * (cell.width + 2), CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(sheet, title, {10, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kInk, 1, cv::LINE_AA);
  cv::Mat frame, crop;
  for (int k = 0; k < frames; ++k) {
    const int row = k / kPerRow, col = k % kPerRow;
    for (int which = 0; which < 2; ++which) {
      const PlannedFrame& f = which == 0 ? pairwise.frames[size_t(k)] : blended.frames[size_t(k)];
      if (which == 0) {
        pair.render(to_model[size_t(f.from_viseme)], to_model[size_t(f.to_viseme)],
                    f.from_viseme == f.to_viseme ? 0.0 : f.alpha, frame);
      } else {
        std::vector<morph::VisemeWeight> blend;
        for (const WeightedViseme& e : f.blend) blend.push_back({to_model[size_t(e.viseme)], e.weight});
        blender.render(blend, frame);
      }
      cv::resize(frame(mouth), crop, cell, 0, 0, cv::INTER_AREA);
      const int x = label + col * (cell.width + 2);
      const int y = top + row * band + which * (cell.height + 18) + 14;
      crop.copyTo(sheet(cv::Rect(x, y, cell.width, cell.height)));
      const bool reach = which == 1 ? f.must_reach : f.closed_lip;
      if (reach) cv::rectangle(sheet, {x, y}, {x + cell.width - 1, y + cell.height - 1}, kReach, 2);
      if (col == 0)
        cv::putText(sheet, which == 0 ? "0" : cv::format("%.2f", amount), {10, y + cell.height / 2},
                    cv::FONT_HERSHEY_SIMPLEX, 0.5, kInk, 1, cv::LINE_AA);
      if (which == 0)
        cv::putText(sheet, std::to_string(k), {x + 2, y - 3}, cv::FONT_HERSHEY_SIMPLEX, 0.36, kInk, 1,
                    cv::LINE_AA);
    }
  }
  if (!cv::imwrite(path, sheet))
    throw Error("cannot write the contact sheet; check the directory exists and is writable", path);
}

}  // namespace miketalk
