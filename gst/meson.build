# SPDX-License-Identifier: LGPL-2.1-or-later
# gst/: the `miketalk` plugin, thin GStreamer glue over libmiketalk.
gst_inc = include_directories('.')

# The one wire format of the utterance timeline (timeline-event.h), for the
# plugin and for tests and programs that read or write the event.
# Its value rules are lib's (lib/timeline/timeline_rules.h).
libmiketalk_gst_event = static_library('miketalk_gst_event', files('timeline-event.cc'),
  include_directories : [gst_inc, lib_inc],
  dependencies : [gst_dep, libmiketalk_dep],
  pic : true)
timeline_event_dep = declare_dependency(link_with : libmiketalk_gst_event,
  include_directories : [gst_inc, lib_inc],
  dependencies : [gst_dep, libmiketalk_dep])

# Each element adds its sources and dependencies here, and one
# GST_ELEMENT_REGISTER line in plugin.cc.
plugin_sources = files('plugin.cc', 'text-pad.cc')
plugin_deps = [timeline_event_dep, gst_dep, gstbase_dep, gstaudio_dep]

# festivalsrc (docs/festivalsrc.md)
plugin_sources += files('festivalsrc.cc')
plugin_deps += [libmiketalk_tts_dep]

# vismorph (docs/vismorph.md)
plugin_sources += files('vismorph.cc', 'vismorph-audio.cc', 'vismorph-video.cc', 'vismorph-pad-task.cc')
plugin_deps += [libmiketalk_dep, gstvideo_dep]

# speechalign (docs/speechalign.md)
plugin_sources += files('speechalign.cc')
plugin_deps += [libmiketalk_dtw_dep]

gstmiketalk = shared_library('gstmiketalk', plugin_sources,
  dependencies : plugin_deps,
  cpp_args : ['-DMIKETALK_VERSION="@0@"'.format(meson.project_version()), '-DPACKAGE="gst-miketalk"',
              '-DMIKETALK_PACKAGE_NAME="@0@"'.format(miketalk_package_name),
              '-DMIKETALK_PACKAGE_ORIGIN="@0@"'.format(miketalk_package_origin)],
  # Export only the plugin symbols (Festival itself runs in miketalk-festival-helper).
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : plugins_install_dir)
