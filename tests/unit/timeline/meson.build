# unit tests of lib/timeline
test('unit-timeline',
  executable('test-timeline', files('test_viseme_targets.cc', 'test_frame_plan.cc', 'test_plan_properties.cc',
      'test_timeline_text.cc', 'test_lead_in.cc',
      'test_output_clock.cc', 'test_timeline_bounds.cc', 'test_schedule.cc', 'test_frame_grid.cc', 'test_exposure.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  depends : radio_phonemap, env : unit_test_env, suite : 'unit', protocol : 'gtest')
