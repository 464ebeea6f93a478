# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/morph; with the synthetic subject present they also morph
# the default model built at build time (data/models/default) with its real
# optical flow.
test_morph_sources = files('test_changed_bands.cc', 'test_pair_morph.cc', 'test_morpher.cc', 'test_morph_quality.cc',
  'test_multi_morph.cc', 'test_exposure_average.cc', 'leak_check_before_exit.cc')
test_morph_depends = []
# -Ddefault_model=false (the sanitizer build): the model is copied in from
# the normal build (scripts/ci-sanitize), so these tests still run.
if is_variable('default_model') or not get_option('default_model')
  test_morph_sources += files('test_default_model_morph.cc', 'test_expression_compositor.cc',
    'test_head_motion_truth.cc', 'test_compositor_fast_path.cc')
  if is_variable('default_model')
    test_morph_depends += default_model
  endif
endif
# timeout: a hang guard, not a speed check. 94 s here at a load of 15 (the
# multi-way tests run both geometries since the own-flows change, and
# MultiWayOwnFlowsAsMeasured renders 80 blends three ways); 240 leaves room.
test('unit-morph',
  executable('test-morph', test_morph_sources,
    dependencies : [libmiketalk_dep, gtest_dep]),
  depends : test_morph_depends,
  # 58-68 s on the shared 2-core machine at load 10-14, 94 s at load 15 with
  # the own-flows tests (2026-12-22; 89 s in CI's sanitizer pass before them): more than half of 120 s, too little for a slower runner.
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 300)
