# GstHarness tests of festivalsrc (the plugin from the build tree) and of the
# timeline event wire format.
test('elements-festivalsrc',
  executable('test-festivalsrc', files('test_festivalsrc.cc'),
    dependencies : [timeline_event_dep, gstcheck_dep, gst_dep, gtest_dep]),
  env : element_test_env, suite : 'elements', protocol : 'gtest', depends : gstmiketalk, timeout : 180)
test('elements-timeline-event',
  executable('test-timeline-event', files('test_timeline_event.cc'),
    dependencies : [timeline_event_dep, gst_dep, gtest_dep]),
  env : element_test_env, suite : 'elements', protocol : 'gtest')
