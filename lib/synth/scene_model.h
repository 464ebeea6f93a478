// SPDX-License-Identifier: LGPL-2.1-or-later
// The synthetic subject as a stack of layers at one image size: canonical
// textures (painted once, at two texels per pixel) and the per-point evaluation
// that inverts each layer's displacement and composites front to back.
#pragma once

#include <mutex>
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

  // For a moved head (evaluateMoved): the pixel where the backdrop, which
  // does not move, is looked up, while the head's layers are evaluated at
  // the point the head's motion brings there.
  struct Backdrop {
    double px = 0, py = 0;
  };

  // Evaluates image point (px, py) (pixels) of the pose. colour and sample may
  // be null. With `moved`, (px, py) is the head's point and the backdrop is
  // looked up at moved->px, py; the skin is then read at two texels per pixel
  // everywhere (the head's points fall between pixels).
  void evaluate(const geo::Coeffs& c, double px, double py, Warm& warm, tex::Bgr* colour, Sample* sample,
                const Backdrop* moved = nullptr) const;

  // Every pixel of the pose, in parallel by rows: bgr (CV_8UC3) and/or samples
  // (row-major, width*height).
  void evaluateImage(const geo::Coeffs& c, cv::Mat* bgr, std::vector<Sample>* samples) const;

  // The pixels of `region` only (CV_8UC3 of its size), each as evaluateImage
  // computes it; a row's Newton warm start begins at the region's left edge.
  void evaluateRegion(const geo::Coeffs& c, cv::Rect region, cv::Mat& bgr) const;

  // Every pixel with the head moved: pixel p shows the head's layers at
  // image_to_head * p (the inverse of the head's motion) over the backdrop at
  // p. bgr and/or samples as evaluateImage.
  void evaluateMoved(const geo::Coeffs& c, const cv::Matx23d& image_to_head, cv::Mat* bgr,
                     std::vector<Sample>* samples) const;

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
  // The same for a moved head: skin_fine_ where skinTexture gives skin_.
  const Texture& movedSkinTexture(geo::Vec u) const;

  bool solveSkin(geo::Side side, const geo::Coeffs& c, geo::Vec p, geo::Vec& u) const;

  geo::Vec toUnits(double px, double py) const { return {(px - cx_) / s_, py / s_}; }

  cv::Size size_;
  double s_;   // pixels per design unit
  double cx_;  // pixel x of the design centre line
  Texture skin_, skin_detail_, skin_eyes_, upper_teeth_, lower_teeth_, tongue_, cavity_, backdrop_;
  // The whole skin at two texels per pixel, painted at the first moved-head
  // render only (a moved head is seen between pixels everywhere), so that
  // constructing a face costs what it did.
  mutable std::once_flag fine_once_;
  mutable Texture skin_fine_;
};

}  // namespace miketalk::synth
