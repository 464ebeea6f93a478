// SPDX-License-Identifier: LGPL-2.1-or-later
// The canonical (rest-pose) colours of the synthetic subject's layers, as
// procedural functions of design coordinates (see face_geometry.h). Shading is
// baked into the texture, so it moves with the surface and the ground truth stays
// exact. All functions are deterministic (procedural.h).
#pragma once

namespace miketalk::synth::tex {

struct Bgr {
  double b = 0, g = 0, r = 0;
};

Bgr skin(double x, double y);        // face, lips, eyes, brows, nose, hair, ears
Bgr upperTeeth(double x, double y);  // upper teeth and gum
Bgr lowerTeeth(double x, double y);  // lower teeth and gum
Bgr tongue(double x, double y);
Bgr cavity(double x, double y);
Bgr backdrop(double x, double y);  // neck, shoulders, background

}  // namespace miketalk::synth::tex
