# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/timeline
test('unit-timeline',
  executable('test-timeline', files('test_viseme_targets.cc', 'test_frame_plan.cc', 'test_plan_properties.cc',
      'test_timeline_text.cc', 'test_lead_in.cc',
      'test_output_clock.cc', 'test_timeline_bounds.cc', 'test_schedule.cc', 'test_frame_grid.cc',
      'test_exposure.cc', 'test_timeline_remainder.cc', 'test_timeline_rules.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  depends : radio_phonemap, env : unit_test_env, suite : 'unit', protocol : 'gtest')

# lib/timeline/coarticulation: dominance blending over generated utterances
test('unit-coarticulation',
  executable('test-coarticulation', files('test_coarticulation.cc', 'test_coarticulated_plan.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  depends : [radio_phonemap, radio_dominance], env : unit_test_env, suite : 'unit', protocol : 'gtest')
