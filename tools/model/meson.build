# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/model: miketalk-model (build / info / verify face models; from-video).
# from-video decodes the recording's sound with GStreamer (the tool may; lib/ may not).
gstapp_dep = dependency('gstreamer-app-1.0', version : '>= 1.22')
miketalk_model = executable('miketalk-model',
  files('miketalk_model.cc', 'from_video.cc', 'from_video_expressions.cc', 'from_video_background.cc', 'recording_audio.cc',
    'recording_report.cc'),
  dependencies : [libmiketalk_dep, gst_dep, gstapp_dep],
  install : true)
