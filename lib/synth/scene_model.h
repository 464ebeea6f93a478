// SPDX-License-Identifier: LGPL-2.1-or-later
// The synthetic subject as a stack of layers at one image size: canonical
// textures (painted once, at two texels per pixel) and the per-point evaluation
// that inverts each layer's displacement and composites front to back.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "synth/face_geometry.h"
#include "synth/face_texture.h"
#include "synth/synthetic_face.h"

namespace miketalk::synth {

class SceneModel {
 public:
  explicit SceneModel(cv::Size size);

  // What one image point shows.
  struct Sample {
    Surface front = Surface::kBackdrop;
    float coverage = 1;                  // alpha of the front surface
    bool pure = true;                    // one surface point fills the point (no edge blending)
    geo::Side side = geo::Side::kUpper;  // which skin field, for kSkin
    geo::Vec u;                          // canonical design coordinates of the front surface point
    float head = 0;                      // coverage of everything in front of the backdrop (the head)
  };

  // Newton warm starts carried along a row (never across rows, so results do not
  // depend on how rows are split between threads).
  struct Warm {
    bool has_upper = false, has_lower = false;
    geo::Vec upper, lower;
  };

  // Evaluates image point (px, py) (pixels) of the pose. colour and sample may be null.
  void evaluate(const geo::Coeffs& c, double px, double py, Warm& warm, tex::Bgr* colour,
                Sample* sample) const;

  // Every pixel of the pose, in parallel by rows: bgr (CV_8UC3) and/or samples
  // (row-major, width*height).
  void evaluateImage(const geo::Coeffs& c, cv::Mat* bgr, std::vector<Sample>* samples) const;

  // The backdrop alone at every pixel (what the head covers), CV_8UC3.
  void evaluateBackdrop(cv::Mat& bgr) const;

  // Image position (pixels) of the canonical point u of surface s in pose c.
  cv::Point2d imagePosition(Surface s, geo::Side side, const geo::Coeffs& c, geo::Vec u) const;

  double minJacobianDeterminant(const geo::Coeffs& c, double step_px) const;

  cv::Size size() const { return size_; }
  double pxPerUnit() const { return s_; }

 private:
  // A canonical texture over a pixel-aligned box, one or two texels per pixel.
  struct Texture {
    double ox = 0, oy = 0;                  // pixel position of texel (0, 0)
    int k = 2;                              // texels per pixel
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // covered box in pixels
    cv::Mat data;                           // CV_32FC3 (b, g, r)
  };
  template <typename Painter>
  Texture paint(double x0_units, double y0_units, double x1_units, double y1_units, int texels_per_px,
                Painter painter) const;
  tex::Bgr sample(const Texture& t, geo::Vec u) const;
  // The skin is looked up between pixels only where it can move; elsewhere one
  // texel per pixel gives the same values at the pixels, for less painting.
  const Texture& skinTexture(geo::Vec u) const;

  bool solveSkin(geo::Side side, const geo::Coeffs& c, geo::Vec p, geo::Vec& u) const;

  geo::Vec toUnits(double px, double py) const { return {(px - cx_) / s_, py / s_}; }

  cv::Size size_;
  double s_;   // pixels per design unit
  double cx_;  // pixel x of the design centre line
  Texture skin_, skin_detail_, skin_eyes_, upper_teeth_, lower_teeth_, tongue_, cavity_, backdrop_;
};

}  // namespace miketalk::synth
