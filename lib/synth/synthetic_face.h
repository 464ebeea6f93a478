// SPDX-License-Identifier: LGPL-2.1-or-later
// The synthetic default subject: a frontal face rendered deterministically from
// a few articulatory parameters, with exact ground truth (docs/synthetic-subject.md).
//
// The face is a set of canonical textured layers (skin, upper teeth, lower teeth,
// tongue, mouth cavity, backdrop). Each layer is moved by a displacement field that
// is linear in the articulation parameters, so the true in-between of poses a and b
// at t is exactly render(lerp(a, b, t)), and the true correspondence between any two
// poses follows from inverting one displacement and applying the other.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk::synth {

// The articulatory parameters of one mouth pose. Values outside the documented
// ranges are clamped by the renderer (the displacement fields are only guaranteed
// to be fold-free inside them).
struct Articulation {
  float jaw_open = 0;         // 0 closed .. 1 wide open: jaw and chin drop with it
  float lip_spread = 0;       // -1 narrow .. 1 spread (lip width)
  float rounding = 0;         // 0..1 lips form an 'o'
  float protrusion = 0;       // 0..1 lips pushed forward (look fuller)
  float upper_lip_raise = 0;  // 0..1
  float lower_lip_raise = 0;  // -1..1
  float lower_lip_tuck = 0;   // 0..1 lower lip under the upper teeth (f, v)
  float teeth = 0;            // 0..1 how much teeth show when the lips part
  float tongue = 0;           // 0..1 tongue raised / visible
  // Expressions (every viseme has them at 0; the model's expression layers
  // are these at full strength with the mouth at rest):
  float blink = 0;  // 0 open .. 1 eyes closed (upper lids down to the lower lids)
  float brow = 0;   // 0 rest .. 1 brows raised by 7 units
  float gaze = 0;   // -1 irises 4.5 units to the image's left .. 1 to its right
};

// Component-wise (1 - t) * a + t * b.
Articulation lerp(const Articulation& a, const Articulation& b, float t);

// The same pose with every parameter clamped to its range.
Articulation clamped(const Articulation& a);

// The 16 visemes of DESIGN.md's table by name ("p","f","t","w","ch","k","i","e",
// "aa","uh","@@","oo","u","w-au","o-ou","#"); throws miketalk::Error for other
// names. "#" is the closed relaxed mouth (all parameters zero).
const Articulation& visemeArticulation(const std::string& viseme);
// The 16, in the order above (= data/phonemaps/radio.phonemap).
const std::vector<std::string>& visemeNames();
// File-name-safe form of a viseme name: '#' -> "sil", "@@" -> "er", others unchanged.
std::string visemeSlug(const std::string& viseme);

// What is seen at a pixel: the front-most surface.
enum class Surface : std::uint8_t {
  kSkin = 1,        // face, lips, hair, ears (one continuous surface, cut at the lips)
  kUpperTeeth = 2,  // upper teeth and gum, fixed to the skull
  kLowerTeeth = 3,  // lower teeth and gum, moving with the jaw
  kTongue = 4,
  kCavity = 5,    // the dark inside of the mouth
  kBackdrop = 6,  // neck, shoulders and background (static)
};
// True for the layers only seen through the parted lips.
inline bool isMouthInterior(Surface s) {
  return s == Surface::kUpperTeeth || s == Surface::kLowerTeeth || s == Surface::kTongue ||
         s == Surface::kCavity;
}

class SceneModel;  // lib/synth/scene_model.h

class SyntheticFace {
 public:
  static constexpr int kDefaultWidth = 384;
  static constexpr int kDefaultHeight = 480;

  SyntheticFace();  // kDefaultWidth x kDefaultHeight
  // Even width and height, height >= 240, width >= 0.75 * height (the head must
  // fit); throws miketalk::Error otherwise.
  explicit SyntheticFace(cv::Size size);
  ~SyntheticFace();
  SyntheticFace(const SyntheticFace&) = delete;
  SyntheticFace& operator=(const SyntheticFace&) = delete;
  SyntheticFace(SyntheticFace&&) noexcept;
  SyntheticFace& operator=(SyntheticFace&&) noexcept;

  cv::Size size() const;

  // CV_8UC3 BGR image of the pose; bgr is (re)allocated only if its size/type differ.
  void render(const Articulation& pose, cv::Mat& bgr) const;

  // The background without the head (neck, shoulders, backdrop: what the
  // head covers), CV_8UC3, and the head's matte in the pose (CV_8U: 255 where
  // the head, hair, ears or mouth cover the pixel, its coverage on the edge,
  // 0 on the background): render(pose) = matte * head + (1 - matte) * background.
  void renderBackground(cv::Mat& bgr) const;
  void headMatte(const Articulation& pose, cv::Mat& matte) const;

  // The pixels of render(pose) inside `region` (clipped to the image) only,
  // CV_8UC3 of its size: a truth compared over a box costs the box. Each
  // row's Newton solve starts afresh at the region's left edge; the solves
  // converge to 1e-10 units, so the bytes are render()'s (tested).
  void renderRegion(const Articulation& pose, cv::Rect region, cv::Mat& bgr) const;

  // Head motion's ground truth: the pose with its head (everything the head
  // matte covers: face, hair, ears, mouth) moved rigidly in the image plane
  // over the unmoved backdrop (neck, shoulders, background). The head's point
  // seen at pixel x of render(pose) is seen at head_to_image * (x, 1) (pixels;
  // a similarity: rotation and translation). The head's layers are evaluated
  // exactly at the moved points, their anti-aliased outline included, with
  // the skin's texture at two texels per pixel, so this is the frame a camera
  // would see, not a resampling of render(pose). Throws miketalk::Error for a
  // matrix that cannot be inverted. The identity gives render()'s bytes (at
  // the default size, tested).
  void renderMovedHead(const Articulation& pose, const cv::Matx23d& head_to_image, cv::Mat& bgr) const;
  // The moved head's matte (CV_8U as headMatte), under the same motion.
  void movedHeadMatte(const Articulation& pose, const cv::Matx23d& head_to_image, cv::Mat& matte) const;

  // True dense correspondence from the image of `from` to the image of `to`:
  // flow(p) = (dx,dy) so that the surface point seen at p in render(from) is seen
  // at p+flow(p) in render(to); valid(p) = 255 where that point is visible in both
  // images, else 0. A pixel is valid only when it shows one surface cleanly in both
  // images: pixels whose footprint straddles an occlusion edge (the lips' cut, the
  // face outline, the teeth edges) are invalid, so a bilinear lookup at p+flow(p)
  // reads that surface only. flow is defined (from the front surface) everywhere.
  void correspondence(const Articulation& from, const Articulation& to, cv::Mat& flow /*CV_32FC2*/,
                      cv::Mat& valid /*CV_8U*/) const;

  // The front surface at every pixel (CV_8U of Surface values) and, optionally,
  // the coverage of that front surface (CV_32F, 0..1; < 1 on anti-aliased edges).
  void surfaces(const Articulation& pose, cv::Mat& ids, cv::Mat* coverage = nullptr) const;

  // Where the surface point seen at image point p in `from` is in `to`; false if
  // p shows no single surface cleanly. Exact (no grid interpolation).
  bool mapPoint(const Articulation& from, const Articulation& to, cv::Point2d p, cv::Point2d& q) const;

  // Smallest Jacobian determinant of the skin's displacement (both sides of the
  // lips) over the mouth region, on a grid of `step` pixels: > 0 means fold-free.
  double minJacobianDeterminant(const Articulation& pose, double step = 2.0) const;

 private:
  SceneModel* scene_;  // owned; pimpl keeps the textures and geometry out of this header
};

}  // namespace miketalk::synth
