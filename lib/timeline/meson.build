# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/timeline: utterance timeline -> viseme targets -> transitions -> frame plan.
miketalk_sources += files('viseme_targets.cc', 'frame_plan.cc', 'timeline_text.cc', 'output_clock.cc', 'integer_time.cc',
  'timeline_bounds.cc', 'lead_in.cc', 'alpha_schedule.cc', 'exposure.cc',
  'timeline_rules.cc', # the one rule of a well-formed timeline (parser and planner)
  'timeline_remainder.cc', # the rest of an utterance after a seek into it (vismorph)
  'coarticulation.cc', 'weighted_viseme.cc', 'coarticulated_plan.cc')  # dominance blending of viseme targets (docs/lip-sync.md, Coarticulation)
