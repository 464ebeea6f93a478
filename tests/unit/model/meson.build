# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/model; with the synthetic subject present they also check
# the default model built at build time (data/models/default).
test_model_sources = files('test_model_build.cc', 'test_model_errors.cc', 'test_phone_map_binding.cc',
  'test_expression_model.cc')
test_model_depends = []
# -Ddefault_model=false (the sanitizer build): the model is copied in from
# the normal build (scripts/ci-sanitize), so these tests still run.
if is_variable('default_model') or not get_option('default_model')
  test_model_sources += files('test_default_model.cc')
  if is_variable('default_model')
    test_model_depends += default_model
  endif
endif
# Not in parallel with other tests: ResidentMemoryGrowsWithTheFlowsUsed
# drops the flow database's cached pages first, which the kernel cannot do
# while another test process has the same file mapped (it then maps the
# cached large folios whole and the measure is meaningless).
test('unit-model',
  executable('test-model', test_model_sources,
    dependencies : [libmiketalk_dep, gtest_dep]),
  depends : test_model_depends,
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120, is_parallel : false)
