# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/recording (miketalk-model from-video's algorithms)
test('unit-recording',
  executable('test-recording', files('test_recording.cc', 'test_expressions.cc', 'test_head_matte.cc', 'test_clean_face.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
