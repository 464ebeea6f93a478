# SPDX-License-Identifier: LGPL-2.1-or-later
# GstHarness tests of the elements, one folder per element.
element_test_env = environment()
element_test_env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
element_test_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
element_test_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'registry.bin')
element_test_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
element_test_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
# Festival reads one float past a pitch-mark track (docs/testing.md), so
# kal_diphone's samples depend on what the helper's heap held there, and the
# helper lives as long as the test process: a reference run and the run it
# is compared with (FestivalSrc.FlushingSeeks..., speechalign's
# FestivalsOwnAudio...) differed after some test orders. Unfilled (by hand,
# --gtest_shuffle --gtest_repeat=3) 3 of 9 runs failed the seek test; with
# glibc's fill 0 of 24 (165, and 7, 99, 200, 33 as meson test picks at
# random). As for unit-tts: the same fill, and ASan's (whose allocator
# ignores MALLOC_PERTURB_) writing the same two bytes in the sanitizer build.
element_test_env.set('MALLOC_PERTURB_', '165')
element_test_env.append('ASAN_OPTIONS',
  'malloc_fill_byte=90:max_malloc_fill_size=2147483647:free_fill_byte=165:max_free_fill_size=2147483647',
  separator : ':')
subdir('festivalsrc')
subdir('vismorph')
subdir('speechalign')
