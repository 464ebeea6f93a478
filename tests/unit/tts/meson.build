# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/tts (FestivalEngine and its pure parts)
test('unit-tts',
  executable('test-tts',
    files('test_timeline_builder.cc', 'test_text_input.cc', 'test_festival_text.cc', 'test_festival_uri.cc', 'test_utterance_log.cc', 'test_live_queue.cc', 'test_live_schedule.cc', 'test_festival_engine.cc'),
    dependencies : [libmiketalk_tts_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', depends : festival_helper, timeout : 120)

# FestivalEngine against a helper that crashes and hangs on cue.
fake_festival_helper = executable('fake-festival-helper', files('fake_festival_helper.cc'),
  dependencies : [libmiketalk_tts_dep])
crash_test_env = environment()
crash_test_env.set('MIKETALK_FESTIVAL_HELPER', fake_festival_helper.full_path())
test('unit-tts-helper-crash',
  executable('test-tts-helper-crash', files('test_helper_crash.cc'),
    dependencies : [libmiketalk_tts_dep, gtest_dep]),
  env : crash_test_env, suite : 'unit', protocol : 'gtest', depends : fake_festival_helper, timeout : 60)
