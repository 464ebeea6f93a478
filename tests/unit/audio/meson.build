# unit tests of lib/audio
test('unit-audio',
  executable('test-audio', files('test_segment_stretcher.cc', 'test_stretch_pitch.cc', 'audio_test_util.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
