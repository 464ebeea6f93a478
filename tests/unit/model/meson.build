# unit tests of lib/model
test('unit-model',
  executable('test-model', files('test_model_build.cc', 'test_model_errors.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
