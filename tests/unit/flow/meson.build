# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/flow
test('unit-flow',
  executable('test-flow', files('test_flow.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
