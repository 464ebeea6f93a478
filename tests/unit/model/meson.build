# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/model; with the synthetic subject present they also check
# the default model built at build time (data/models/default).
test_model_sources = files('test_model_build.cc', 'test_model_errors.cc', 'test_phone_map_binding.cc',
  'test_expression_model.cc')
test_model_depends = []
# -Ddefault_model=false (the sanitizer build): the model is copied in from
# the normal build (scripts/ci-sanitize), so these tests still run.
if is_variable('default_model') or not get_option('default_model')
  test_model_sources += files('test_default_model.cc', 'test_png_decode.cc')
  if is_variable('default_model')
    test_model_depends += default_model
  endif
endif
# ResidentMemoryGrowsWithTheFlowsUsed measures a private copy of the default
# model, so it runs beside other tests that map the build's database.
test('unit-model',
  executable('test-model', test_model_sources,
    dependencies : [libmiketalk_dep, gtest_dep]),
  depends : test_model_depends,
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
