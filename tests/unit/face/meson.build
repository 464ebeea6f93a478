# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/face: the living face's behaviour planner
test('unit-face',
  executable('test-face', files('test_behaviour.cc', 'test_speech_cues.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest')
