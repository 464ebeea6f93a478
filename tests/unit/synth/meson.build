# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/synth
test('unit-synth',
  executable('test-synth', files('test_articulation.cc', 'test_synthetic_face.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
