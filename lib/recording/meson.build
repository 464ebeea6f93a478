# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/recording: a face model from a recorded video (docs/recording.md): which
# frames stand for which viseme, the reading script's coverage, finding the face,
# head stabilisation and brightness normalisation, exemplar choice.
miketalk_sources += files('viseme_candidates.cc', 'script_coverage.cc', 'face_layout.cc',
  'head_registration.cc', 'exemplar_choice.cc', 'static_plate.cc', 'still_mouth.cc', 'clean_face.cc',
  'expression_finder.cc', 'expression_layer.cc', 'head_matte.cc')
