# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/align
test('unit-align',
  executable('test-align', files('test_label_formats.cc', 'test_label_timeline.cc', 'test_timeline_writers.cc',
      'test_pause_finder.cc', 'test_sphinx_aligner.cc', 'test_dtw_core.cc', 'test_dtw_aligner.cc',
      'test_text_cut.cc'),
    dependencies : [libmiketalk_dtw_dep, gtest_dep]),
  # 7.4-8.6 s at load 10-14 here (2026-12-22): a quarter of meson's default 30 s.
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
