# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/recording-truth: a synthetic recording with known truth for
# miketalk-model from-video, and the measures of a model built from it.
miketalk_recording_truth = executable('miketalk-recording-truth', files('miketalk_recording_truth.cc', 'take_expressions.cc', 'still_camera_truth.cc', 'still_flicker.cc'),
  dependencies : [libmiketalk_dep, json_glib_dep])
