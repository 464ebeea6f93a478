// SPDX-License-Identifier: LGPL-2.1-or-later
// What the face does besides the mouth, at one instant: the state the
// behaviour model (lib/face/behaviour.h) plans per frame and the expression
// compositor (lib/morph/expression_compositor.h) renders over a mouth frame.
// All zero is the model's rest pose: a frame with a zero FaceState is the
// mouth frame unchanged, byte for byte.
#pragma once

namespace miketalk::face {

struct FaceState {
  double blink = 0;           // eyelids: 0 open .. 1 closed
  double brow = 0;            // brows: 0 rest .. 1 fully raised
  double gaze = 0;            // irises: -1 to the image's left .. 0 ahead .. 1 right
  double head_angle_deg = 0;  // head rotation in the image plane, counter-clockwise
  double head_dx_px = 0;      // head translation in pixels of the model's image
  double head_dy_px = 0;      // (x right, y down)

  bool atRest() const {
    return blink == 0 && brow == 0 && gaze == 0 && head_angle_deg == 0 && head_dx_px == 0 && head_dy_px == 0;
  }
};

}  // namespace miketalk::face
