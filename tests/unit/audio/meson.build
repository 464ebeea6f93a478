# SPDX-License-Identifier: LGPL-2.1-or-later
# unit tests of lib/audio
test('unit-audio',
  executable('test-audio', files('test_segment_stretcher.cc', 'test_stretch_pitch.cc', 'audio_test_util.cc'),
    dependencies : [libmiketalk_dep, gtest_dep]),
  env : unit_test_env, suite : 'unit', protocol : 'gtest', timeout : 120)

# On demand (docs/lip-sync.md): how a real plan's stretch changed the audio.
executable('measure-plan-stretch', files('measure_plan_stretch.cc', 'audio_test_util.cc'))
