// SPDX-License-Identifier: LGPL-2.1-or-later
#include "still_flicker.h"

#include <fstream>

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace miketalk {

cv::Mat stillPixels(const std::vector<cv::Mat>& true_stills) {
  cv::Mat still(true_stills.at(0).size(), CV_8U, cv::Scalar(255));
  for (const cv::Mat& s : true_stills) {
    cv::Mat d, largest;
    cv::absdiff(s, true_stills[0], d);
    std::vector<cv::Mat> ch;
    cv::split(d, ch);
    largest = cv::max(cv::max(ch[0], ch[1]), ch[2]);
    still &= largest <= 1;
  }
  cv::erode(still, still, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  return still;
}

StillFlicker measureStillFlicker(const std::string& raw, cv::Size size, const cv::Mat& still,
                                 cv::Rect speech) {
  std::ifstream in(raw, std::ios::binary);
  if (!in) throw Error("cannot read the rendered frames", raw);
  const size_t bytes = size_t(size.area()) * 3;
  cv::Mat speech_still = cv::Mat::zeros(size, CV_8U);
  still(speech & cv::Rect(cv::Point(), size)).copyTo(speech_still(speech & cv::Rect(cv::Point(), size)));
  StillFlicker f;
  f.still_pixels = cv::countNonZero(still);
  f.still_speech_pixels = cv::countNonZero(speech_still);
  cv::Mat prev, cur(size, CV_8UC3), d;
  double sum_whole = 0, sum_speech = 0;
  while (in.read(reinterpret_cast<char*>(cur.data), std::streamsize(bytes))) {
    if (!prev.empty()) {
      cv::absdiff(cur, prev, d);
      const cv::Scalar w = cv::mean(d, still), s = cv::mean(d, speech_still);
      sum_whole += (w[0] + w[1] + w[2]) / 3, sum_speech += (s[0] + s[1] + s[2]) / 3;
    }
    cur.copyTo(prev);
    ++f.frames;
  }
  if (in.gcount() != 0)
    throw Error("the rendered frames are not a whole number of " + std::to_string(size.width) + "x" +
                    std::to_string(size.height) + " BGR frames",
                raw);
  if (f.frames < 2) throw Error("the rendered sentence has fewer than two frames", raw);
  f.whole = sum_whole / (f.frames - 1), f.speech = sum_speech / (f.frames - 1);
  return f;
}

}  // namespace miketalk
