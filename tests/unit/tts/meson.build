# unit tests of lib/tts (FestivalEngine and its pure parts)
test('unit-tts',
  executable('test-tts',
    files('test_timeline_builder.cc', 'test_text_input.cc', 'test_festival_uri.cc', 'test_utterance_log.cc', 'test_live_queue.cc', 'test_festival_engine.cc'),
    dependencies : [libmiketalk_tts_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)
