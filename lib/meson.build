# SPDX-License-Identifier: LGPL-2.1-or-later
# libmiketalk: every algorithm of the project, with no GStreamer in it.
# Each folder appends its sources to miketalk_sources (and deps to miketalk_deps).
lib_inc = include_directories('.')
miketalk_sources = []
miketalk_deps = [glib_dep, gio_dep, opencv_dep, png_dep, threads_dep]

subdir('common')
subdir('phones')
subdir('synth')
subdir('flow')
subdir('model')
subdir('morph')
subdir('timeline')
subdir('audio')
subdir('align')
subdir('face')
subdir('recording')

libmiketalk = static_library('miketalk', miketalk_sources,
  include_directories : lib_inc,
  dependencies : miketalk_deps,
  pic : true)
libmiketalk_dep = declare_dependency(link_with : libmiketalk,
  include_directories : lib_inc,
  dependencies : miketalk_deps)

# FestivalEngine links Festival, so it is a library of its own: only the
# plugin and the TTS tests and benchmarks pay for it.
subdir('tts')

# The DTW aligner renders the transcript through FestivalEngine, so it
# links libmiketalk_tts (docs/speechalign.md).
libmiketalk_dtw = static_library('miketalk_dtw', files('align/dtw_aligner.cc'),
  include_directories : lib_inc,
  dependencies : [libmiketalk_tts_dep],
  pic : true)
libmiketalk_dtw_dep = declare_dependency(link_with : libmiketalk_dtw,
  include_directories : lib_inc,
  dependencies : [libmiketalk_tts_dep])
