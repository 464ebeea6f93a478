# lib/morph: the morph of paper 5.3-5.4 (docs/morph.md).
miketalk_sources += files(
  'image_metrics.cc',   # PSNR, SSIM, sharpness for quality tables and tests
  'morpher.cc',         # Morpher: a face model's visemes through the pair morph, with a pair cache
  'pair_morph.cc',      # two images, two flows: region-restricted forward-warp morph
  'reference_morph.cc', # the same, plainly over the full frame (the tests' specification)
)
