# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/synth: the synthetic default subject (docs/synthetic-subject.md).
miketalk_sources += files(
  'articulation.cc',
  'expression_set.cc', # the expression layers: poses at full strength, changed regions
  'face_geometry.cc',
  'face_texture.cc',
  'scene_model.cc',
  'synthetic_face.cc',
  'recorded_take.cc',
)
