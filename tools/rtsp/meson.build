# SPDX-License-Identifier: LGPL-2.1-or-later
# miketalk-rtsp: the live face over RTSP (docs/live.md).
if gstrtspserver_dep.found()
  miketalk_rtsp = executable('miketalk-rtsp', files('miketalk_rtsp.cc'),
    dependencies : [gstrtspserver_dep, gst_dep, gio_dep],
    install : true)
endif
