# SPDX-License-Identifier: LGPL-2.1-or-later
# Live-mode tests: festivalsrc is-live=true in real pipelines, the RTP
# loopback, the RTSP server, the embedding examples. They need the system's
# plugins (fakesink, x264enc, opus, rtpbin, rtspsrc), so unlike elements/ the
# system plugin path stays.
live_test_env = environment()
live_test_env.prepend('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
live_test_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'registry.bin')
live_test_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
live_test_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())

test('live-festivalsrc',
  executable('test-live', files('test_live.cc'),
    dependencies : [timeline_event_dep, gst_dep, gtest_dep]),
  env : live_test_env, suite : 'live', protocol : 'gtest', depends : gstmiketalk, timeout : 120)

# The embedding examples, with exact checks on the subtitles they print.
system_python = find_program('/usr/bin/python3', required : false)
if system_python.found()
  test('live-example-c',
    system_python, args : [files('check_subtitles.py'), subtitles_example],
    env : live_test_env, suite : 'live', depends : gstmiketalk, timeout : 60)
  test('live-example-python',
    system_python, args : [files('check_subtitles.py'), system_python.full_path(), subtitles_py],
    env : live_test_env, suite : 'live', depends : gstmiketalk, timeout : 60)
endif

# RTP loopback and the RTSP server: the face needs the default model.
if system_python.found() and is_variable('default_model')
  test('live-face',
    system_python, args : [files('test_live_face.py')],
    env : live_test_env, suite : 'live', depends : [gstmiketalk, default_model], timeout : 60)
  test('live-drift',
    system_python, args : [files('test_live_drift.py')],
    env : live_test_env, suite : 'live', depends : [gstmiketalk, default_model], timeout : 90)
  test('live-rtp',
    system_python, args : [files('test_rtp.py')],
    env : live_test_env, suite : 'live', depends : [gstmiketalk, default_model], timeout : 120)
  if is_variable('miketalk_rtsp')
    test('live-rtsp-festival',
      system_python, args : [files('test_rtsp_festival.py'), miketalk_rtsp],
      env : live_test_env, suite : 'live', depends : [gstmiketalk, default_model, festival_helper], timeout : 120)
    test('live-rtsp',
      system_python, args : [files('test_rtsp.py'), miketalk_rtsp],
      env : live_test_env, suite : 'live', depends : [gstmiketalk, default_model], timeout : 120)
  endif
endif
