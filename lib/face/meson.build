# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/face: the living face's behaviour (blinks, brows, gaze, head motion) as FaceStates over time.
miketalk_sources += files('pulse.cc', 'blink_planner.cc', 'glance_planner.cc', 'brow_planner.cc', 'head_motion.cc',
  'speech_cues.cc', 'behaviour.cc')
