# SPDX-License-Identifier: LGPL-2.1-or-later
# GstHarness tests of festivalsrc (the plugin from the build tree) and of the
# timeline event wire format.
test('elements-festivalsrc',
  executable('test-festivalsrc', files('test_festivalsrc.cc'),
    dependencies : [timeline_event_dep, gstcheck_dep, gst_dep, gtest_dep]),
  env : element_test_env, suite : 'elements', protocol : 'gtest', depends : [gstmiketalk, festival_helper], timeout : 180)
test('elements-timeline-event',
  executable('test-timeline-event', files('test_timeline_event.cc'),
    dependencies : [timeline_event_dep, gst_dep, gtest_dep]),
  env : element_test_env, suite : 'elements', protocol : 'gtest')
test('elements-festivalsrc-plugin-load',
  executable('test-festivalsrc-plugin-load', files('test_plugin_load.cc'),
    dependencies : [gst_dep, gtest_dep]),
  env : element_test_env, suite : 'elements', protocol : 'gtest', depends : [gstmiketalk, festival_helper])
