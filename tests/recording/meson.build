# SPDX-License-Identifier: LGPL-2.1-or-later
# miketalk-model from-video on a synthetic recording with known truth, and its
# bad inputs (docs/recording.md). Needs ffmpeg (libx264, aac) and Festival.
recording_env = environment()
recording_env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
recording_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
recording_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
recording_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'recording.registry')
recording_depends = [miketalk_model, miketalk_recording_truth, radio_phonemap, radio_dominance, gstmiketalk]
test('recording-from-video', find_program('from_video.py'),
     args : ['test', meson.project_build_root(), meson.project_source_root(), meson.current_build_dir() / 'test'],
     env : recording_env, depends : recording_depends, suite : 'recording', timeout : 600, is_parallel : false)
test('recording-from-video-bad-input', find_program('from_video.py'),
     args : ['bad', meson.project_build_root(), meson.project_source_root(), meson.current_build_dir() / 'bad'],
     env : recording_env, depends : recording_depends, suite : 'recording', timeout : 600, is_parallel : false)
benchmark('recording-from-video-full-size', find_program('from_video.py'),
     args : ['bench', meson.project_build_root(), meson.project_source_root(), meson.current_build_dir() / 'bench'],
     env : recording_env, depends : recording_depends, timeout : 1800)
# Peak RSS of 4K takes of three lengths (memory.py; with $MIKETALK_BASELINE_MODEL_TOOL side by side with
# another build, their reports compared).
benchmark('recording-from-video-memory', find_program('memory.py'),
     args : [meson.project_build_root(), meson.project_source_root(), meson.current_build_dir() / 'memory',
             '--model', '--registration'],
     env : recording_env, depends : recording_depends, timeout : 3600)
# 635 s in the whole suite at load 15 (2026-12-22): more than half of the 1200 s it had.
test('recording-expressions', find_program('expressions.py'),
     args : [meson.project_build_root(), meson.project_source_root(), meson.current_build_dir() / 'expressions'],
     env : recording_env, depends : recording_depends, suite : 'recording', timeout : 2400, is_parallel : false)
test('recording-background', find_program('background.py'),
     args : [meson.project_build_root(), meson.project_source_root(), meson.current_build_dir() / 'background'],
     env : recording_env, depends : recording_depends, suite : 'recording', timeout : 900, is_parallel : false)
