# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/tts: FestivalEngine (libmiketalk_tts) and the process Festival runs in.
# The engine does not link Festival: it drives miketalk-festival-helper
# (installed under libexecdir, found by MIKETALK_FESTIVAL_HELPER first) over
# pipes, so a Festival crash or runaway cannot take the host process down.
festival_inc = include_directories('/usr/include/festival', '/usr/include/speech_tools', is_system : true)
festival_lib = cxx.find_library('Festival', dirs : ['/usr/lib'], static : true)
estools_dep = cxx.find_library('estools')
estbase_dep = cxx.find_library('estbase')
eststring_dep = cxx.find_library('eststring')

festival_helper_path = get_option('prefix') / get_option('libexecdir') / 'miketalk-festival-helper'

libmiketalk_tts = static_library('miketalk_tts',
  files('festival_engine.cc', 'helper_process.cc', 'helper_protocol.cc', 'festival_text.cc', 'voice_directory.cc',
        'festival_uri.cc', 'text_input.cc', 'timeline_builder.cc', 'utterance_log.cc', 'live_queue.cc', 'live_schedule.cc', 'markup_text.cc'),
  include_directories : lib_inc,
  cpp_args : ['-DMIKETALK_FESTIVAL_HELPER_PATH="@0@"'.format(festival_helper_path)],
  dependencies : [libmiketalk_dep, threads_dep],
  pic : true)
libmiketalk_tts_dep = declare_dependency(link_with : libmiketalk_tts,
  include_directories : lib_inc,
  dependencies : [libmiketalk_dep, threads_dep])

# Festival itself: only the helper links it.
libmiketalk_festival = static_library('miketalk_festival',
  files('festival_session.cc', 'festival_helper.cc'),
  include_directories : [lib_inc, festival_inc],
  dependencies : [libmiketalk_dep, festival_lib, estools_dep, estbase_dep, eststring_dep])
festival_helper = executable('miketalk-festival-helper', files('festival_helper_main.cc'),
  include_directories : lib_inc,
  link_with : [libmiketalk_festival, libmiketalk_tts],
  dependencies : [libmiketalk_dep, festival_lib, estools_dep, estbase_dep, eststring_dep],
  install : true, install_dir : get_option('libexecdir'))
