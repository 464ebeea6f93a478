# SPDX-License-Identifier: LGPL-2.1-or-later
# GstHarness tests of vismorph (docs/vismorph.md).
# test_vismorph links the element itself, with an in-memory face model, so it
# tests the element apart from the default model; test_vismorph_plugin loads
# the plugin from the build tree with the real default model.
vismorph_gtest_dep = dependency('gtest', main : false)
vismorph_gst_dir = meson.project_source_root() / 'gst'
test_vismorph = executable('test_vismorph',
  'test_vismorph.cc', 'test_living_face.cc', 'test_render_threads.cc', 'test_expression_layer_errors.cc',
  'test_face_model.cc', 'vismorph_harness.cc',
  vismorph_gst_dir / 'vismorph.cc', vismorph_gst_dir / 'vismorph-audio.cc',
  vismorph_gst_dir / 'vismorph-video.cc', vismorph_gst_dir / 'vismorph-pad-task.cc',
  include_directories : include_directories('../../../gst'),
  cpp_args : ['-DGST_PLUGINS_DIR="@0@"'.format(gst_dep.get_variable('pluginsdir')),
    '-DMIKETALK_TEST_PHONEMAP="@0@"'.format(meson.project_source_root() / 'data' / 'phonemaps' / 'radio.phonemap')],
  dependencies : [libmiketalk_dep, gst_dep, gstbase_dep, gstvideo_dep, gstaudio_dep, gstcheck_dep, vismorph_gtest_dep, timeline_event_dep])
test('vismorph', test_vismorph, env : element_test_env, suite : 'elements', timeout : 120)
