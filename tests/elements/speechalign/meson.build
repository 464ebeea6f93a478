# SPDX-License-Identifier: LGPL-2.1-or-later
# GstHarness tests of speechalign (the plugin from the build tree).
speechalign_gtest_dep = dependency('gtest', main : false)
test('elements-speechalign',
  executable('test-speechalign', files('test_speechalign.cc'),
    dependencies : [libmiketalk_dep, timeline_event_dep, gstcheck_dep, gst_dep, speechalign_gtest_dep]),
  env : element_test_env, suite : 'elements', protocol : 'gtest', depends : gstmiketalk,
  # 34-42 s at load 10-14 here, 42 s pinned to one core beside a busy loop (2026-12-22).
  timeout : 300)
