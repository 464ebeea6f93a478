# lib/timeline: utterance timeline -> viseme targets -> transitions -> frame plan.
miketalk_sources += files('viseme_targets.cc', 'frame_plan.cc', 'timeline_text.cc', 'output_clock.cc', 'integer_time.cc', 'timeline_bounds.cc',
  'lead_in.cc', 'alpha_schedule.cc', 'exposure.cc')
