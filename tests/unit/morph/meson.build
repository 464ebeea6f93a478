# unit tests of lib/morph
test('unit-morph',
  executable('test-morph', files('test_pair_morph.cc', 'test_morpher.cc', 'test_morph_quality.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
