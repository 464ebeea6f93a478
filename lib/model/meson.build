# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/model: the face model's manifest, flow database, loader, verifier and builder.
miketalk_sources += files(
  'expression_layers.cc', # blink, brow, gaze layers and the head mask (names, lookup)
  'flow_database.cc',
  'loaded_face_model.cc',
  'manifest.cc',
  'model_builder.cc',
  'model_files.cc',
  'phone_map_binding.cc', # a phone map's viseme indices -> a model's (vismorph, miketalk-plan)
)
