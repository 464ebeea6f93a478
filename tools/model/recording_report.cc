// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording_report.h"

#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace miketalk {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\', out += char(c);
    } else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else {
      out += char(c);
    }
  }
  return out + "\"";
}

std::string num(double v, const char* fmt = "%.6g") {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string rect(const cv::Rect2d& r) {
  return "[" + num(r.x) + ", " + num(r.y) + ", " + num(r.width) + ", " + num(r.height) + "]";
}

void contactSheet(const RecordingReport& r, const std::string& path) {
  // 4 x 4 cells at half size, each with a caption of two lines below it.
  const cv::Size img = r.visemes.empty() ? cv::Size(2, 2) : r.visemes[0].image.size();
  const cv::Size thumb(img.width / 2, img.height / 2);
  // The expression layers follow the visemes, one more row.
  const size_t cells = r.visemes.size() + r.expressions.size();
  const int caption = 34, cols = 4, rows = int((cells + cols - 1) / cols);
  cv::Mat sheet(rows * (thumb.height + caption), cols * thumb.width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t k = 0; k < r.visemes.size(); ++k) {
    const auto& v = r.visemes[k];
    const int x = int(k % cols) * thumb.width, y = int(k / cols) * (thumb.height + caption);
    if (!v.image.empty())
      cv::resize(v.image, sheet(cv::Rect(x, y, thumb.width, thumb.height)), thumb, 0, 0, cv::INTER_AREA);
    char l1[96], l2[96];
    std::snprintf(l1, sizeof l1, "%s  %.2f s  fr %d", v.viseme.c_str(), v.time_s, v.frame);
    std::snprintf(l2, sizeof l2, "res %.1f  %d/%d cand", v.reg.residual, v.usable, v.candidates);
    cv::putText(sheet, l1, {x + 3, y + thumb.height + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.34, {0, 0, 0}, 1,
                cv::LINE_AA);
    cv::putText(sheet, l2, {x + 3, y + thumb.height + 29}, cv::FONT_HERSHEY_SIMPLEX, 0.34, {60, 60, 60}, 1,
                cv::LINE_AA);
  }
  for (size_t k = 0; k < r.expressions.size(); ++k) {
    const auto& e = r.expressions[k];
    const size_t cell = r.visemes.size() + k;
    const int x = int(cell % cols) * thumb.width, y = int(cell / cols) * (thumb.height + caption);
    if (!e.image.empty() && e.image.size() == img)
      cv::resize(e.image, sheet(cv::Rect(x, y, thumb.width, thumb.height)), thumb, 0, 0, cv::INTER_AREA);
    char l1[96], l2[96];
    std::snprintf(l1, sizeof l1, "%s  %.2f s%s", e.name.c_str(), e.time_s, e.marked ? " (m)" : "");
    std::snprintf(l2, sizeof l2, "fr %d  %zu fr  %s %.1f", e.peak, e.frames.size(),
                  e.name == "blink" ? "chg" : "px", e.strength);
    cv::putText(sheet, l1, {x + 3, y + thumb.height + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.34, {0, 0, 0}, 1,
                cv::LINE_AA);
    cv::putText(sheet, l2, {x + 3, y + thumb.height + 29}, cv::FONT_HERSHEY_SIMPLEX, 0.34, {60, 60, 60}, 1,
                cv::LINE_AA);
  }
  if (!cv::imwrite(path, sheet)) throw Error("cannot write the contact sheet", path);
}

}  // namespace

void writeRecordingReport(const RecordingReport& r, const std::string& prefix) {
  const FaceLayout& l = r.layout;
  std::string j = "{\n";
  j += "  \"recording\": " + quoted(r.recording) + ",\n";
  j += "  \"fps\": " + num(r.fps) + ",\n  \"frames\": " + std::to_string(r.frames) + ",\n";
  j += "  \"frame_size\": [" + std::to_string(r.frame_size.width) + ", " +
       std::to_string(r.frame_size.height) + "],\n";
  j += "  \"rotation_degrees\": " + std::to_string(r.rotation) + ",\n";
  j += "  \"audio_seconds\": " + num(r.audio_seconds) + ",\n";
  j += "  \"reference_frame\": " + std::to_string(r.reference_frame) + ",\n";
  j += "  \"layout\": {\"face\": " + rect(l.face) + ", \"source\": " + rect(l.source) +
       ", \"scale\": " + num(l.scale, "%.9g") + ", \"working\": [" + std::to_string(l.working.width) + ", " +
       std::to_string(l.working.height) + "], \"crop\": " + rect(l.crop) + ", \"mouth\": " + rect(l.mouth) +
       ", \"speech\": " + rect(l.speech) + ", \"stable\": " + rect(l.stable) + "},\n";
  j += "  \"visemes\": [";
  for (size_t k = 0; k < r.visemes.size(); ++k) {
    const auto& v = r.visemes[k];
    j += std::string(k ? "," : "") + "\n    {\"viseme\": " + quoted(v.viseme) +
         ", \"phone\": " + quoted(v.phone) + ", \"frame\": " + std::to_string(v.frame) +
         ", \"time_s\": " + num(v.time_s, "%.4f") + ", \"candidates\": " + std::to_string(v.candidates) +
         ", \"usable\": " + std::to_string(v.usable) + ", \"averaged\": " + std::to_string(v.averaged) +
         ", \"residual\": " + num(v.reg.residual, "%.4f") + ", \"ecc\": " + num(v.reg.ecc, "%.6f") +
         ", \"gain\": [" + num(v.reg.gain[0], "%.5f") + ", " + num(v.reg.gain[1], "%.5f") + ", " +
         num(v.reg.gain[2], "%.5f") + "], \"warp_frame_px\": [";
    for (int e = 0; e < 6; ++e) j += (e ? ", " : "") + num(v.warp_frame_px(e / 3, e % 3), "%.9g");
    j += "]}";
  }
  j += "\n  ],\n  \"transitions\": [";
  for (size_t k = 0; k < r.transitions.size(); ++k) {
    const auto& t = r.transitions[k];
    j += std::string(k ? "," : "") + "\n    {\"from\": " + quoted(t.from) + ", \"to\": " + quoted(t.to) +
         ", \"frames\": [";
    for (size_t f = 0; f < t.frames.size(); ++f) j += (f ? ", " : "") + std::to_string(t.frames[f]);
    j += "]}";
  }
  j += "\n  ],\n  \"phones\": [";
  for (size_t k = 0; k < r.phones.size(); ++k)
    j += std::string(k ? ", " : "") + "[" + quoted(r.phones[k].name) + ", " +
         num(r.phones[k].start_s, "%.4f") + ", " + num(r.phones[k].end_s, "%.4f") + "]";
  j += "],\n  \"expressions\": [";
  for (size_t k = 0; k < r.expressions.size(); ++k) {
    const auto& e = r.expressions[k];
    j += std::string(k ? "," : "") + "\n    {\"name\": " + quoted(e.name) + ", \"frame\": " + std::to_string(e.peak) +
         ", \"time_s\": " + num(e.time_s, "%.4f") + ", \"marked\": " + (e.marked ? "true" : "false") +
         ", \"strength\": " + num(e.strength, "%.4f") + ", \"frames\": [";
    for (size_t f = 0; f < e.frames.size(); ++f) j += (f ? ", " : "") + std::to_string(e.frames[f]);
    j += "], \"mask_pixels\": " + std::to_string(e.mask_pixels) + ", \"mask_box\": " + rect(e.mask_box) +
         ", \"residual\": " + num(e.reg.residual, "%.4f") + ", \"warp_frame_px\": [";
    for (int c = 0; c < 6; ++c) j += (c ? ", " : "") + num(e.warp_frame_px(c / 3, c % 3), "%.9g");
    j += "]}";
  }
  j += std::string("\n  ],\n  \"expression_eyes_from_cascade\": ") +
       (r.expression_regions_found ? "true" : "false") + ",\n  \"concatenated\": " + std::to_string(r.concatenated) + ",\n";
  if (r.head_mask_pixels >= 0)
    j += "  \"head_mask_pixels\": " + std::to_string(r.head_mask_pixels) +
         ", \"background_differing_share\": " + num(r.background_differing_share, "%.4f") + ",\n";
  j += "  \"peak_rss_kb\": " + std::to_string(r.peak_rss_kb) + "\n}\n";
  const std::string path = prefix + ".json";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || std::fwrite(j.data(), 1, j.size(), f) != j.size() || std::fclose(f) != 0)
    throw Error("cannot write the report", path);
  contactSheet(r, prefix + ".png");
}

}  // namespace miketalk
