# SPDX-License-Identifier: LGPL-2.1-or-later
# One GoogleTest program per lib/ area; each area's file adds its own.
unit_test_env = environment()
unit_test_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
unit_test_env.set('MIKETALK_SOURCE_DIR', meson.project_source_root())
unit_test_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())

test('unit-phones',
  executable('test-phones', files('test_phone_map.cc', 'test_error.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest')

test('unit-common',
  executable('test-common', files('test_ordered_stages.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest')

foreach area : ['synth', 'flow', 'model', 'morph', 'timeline', 'audio', 'tts', 'align', 'face', 'recording']
  subdir(area)
endforeach
