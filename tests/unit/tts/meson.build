# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/tts (FestivalEngine and its pure parts)

# Festival 2.5.0 reads one float past the end of a pitch-mark track (UniSyn's
# make_segment_single_mapping, docs/testing.md), so kal_diphone's samples
# depend on what the allocator left there. So that our helper and text2wave
# read the same bytes, both processes fill the heap alike: glibc's
# MALLOC_PERTURB_=165 fills allocations with 0x5a and freed memory with 0xa5,
# and in the sanitizer build (where ASan's allocator ignores it) ASan's fill
# options write the same two bytes. (meson test sets a random MALLOC_PERTURB_
# for every test that sets none: that is why the GCC build matched before;
# by hand the test fails without it.) Appended to what the caller sets.
tts_test_env = environment()
tts_test_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
tts_test_env.set('MIKETALK_SOURCE_DIR', meson.project_source_root())
tts_test_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
tts_test_env.set('MALLOC_PERTURB_', '165')
tts_test_env.append('ASAN_OPTIONS',
  'malloc_fill_byte=90:max_malloc_fill_size=2147483647:free_fill_byte=165:max_free_fill_size=2147483647',
  separator : ':')
test('unit-tts',
  executable('test-tts',
    files('test_timeline_builder.cc', 'test_text_input.cc', 'test_festival_text.cc', 'test_festival_uri.cc', 'test_utterance_log.cc', 'test_live_queue.cc', 'test_live_schedule.cc', 'test_festival_engine.cc', 'test_helper_tunables.cc'),
    dependencies : [libmiketalk_tts_dep, gtest_dep]),
  env : tts_test_env, suite : 'unit', protocol : 'gtest', depends : festival_helper, timeout : 120)

# FestivalEngine against a helper that crashes and hangs on cue.
fake_festival_helper = executable('fake-festival-helper', files('fake_festival_helper.cc'),
  dependencies : [libmiketalk_tts_dep])
crash_test_env = environment()
crash_test_env.set('MIKETALK_FESTIVAL_HELPER', fake_festival_helper.full_path())
test('unit-tts-helper-crash',
  executable('test-tts-helper-crash', files('test_helper_crash.cc'),
    dependencies : [libmiketalk_tts_dep, gtest_dep]),
  env : crash_test_env, suite : 'unit', protocol : 'gtest', depends : fake_festival_helper, timeout : 60)
