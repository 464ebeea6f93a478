# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/morph: the morph of paper 5.3-5.4 (docs/morph.md).
miketalk_sources += files(
  'blend_renderer.cc',  # a viseme blend by the cheapest exact morph (image, 2-way, multi-way)
  'changed_bands.cc',   # which row bands of a frame changed (vismorph converts only those)
  'exposure_average.cc', # the shutter: the mean of sub-frame morphs
  'expression_compositor.cc', # a FaceState over a mouth frame: masked expression morphs, head warp
  'head_composite.cc',  # the head warp's per-pixel halves: premultiply by the matte, composite over
  'head_warp.cc',       # the head warp by parts: warpAffine's map, background and solid head skipped
  'mask_blend.cc',      # an expression's morph into the frame through its feathered mask, vectorised
  'expression_quality.cc', # the compositor against the synthetic subject's truth (table, test floors)
  'image_metrics.cc',   # PSNR, SSIM, sharpness for quality tables and tests
  'morph_quality.cc',   # the morph and a cross-dissolve against the synthetic subject's truth
  'morpher.cc',         # Morpher: a face model's visemes through the pair morph, with a pair cache
  'multi_morph.cc',     # up to four visemes at once: reference geometry, renormalised hole-aware blend
  'multi_quality.cc',   # random 3- and 4-viseme blends against the synthetic subject's truth
  'pair_morph.cc',      # two images, two flows: region-restricted forward-warp morph
  'reference_morph.cc', # the same, plainly over the full frame (the tests' specification)
  'synthetic_truth.cc', # the synthetic subject as a model with true flows, and true in-betweens
)
