# lib/tts: FestivalEngine (its own static library, libmiketalk_tts), so that
# only the plugin and the TTS tests and tools link Festival.
festival_inc = include_directories('/usr/include/festival', '/usr/include/speech_tools', is_system : true)
festival_lib = cxx.find_library('Festival', dirs : ['/usr/lib'], static : true)
estools_dep = cxx.find_library('estools')
estbase_dep = cxx.find_library('estbase')
eststring_dep = cxx.find_library('eststring')

libmiketalk_tts = static_library('miketalk_tts',
  files('festival_engine.cc', 'festival_session.cc', 'festival_uri.cc', 'text_input.cc', 'timeline_builder.cc', 'utterance_log.cc', 'live_queue.cc', 'markup_text.cc'),
  include_directories : [lib_inc, festival_inc],
  dependencies : [libmiketalk_dep, festival_lib, estools_dep, estbase_dep, eststring_dep],
  pic : true)
libmiketalk_tts_dep = declare_dependency(link_with : libmiketalk_tts,
  include_directories : lib_inc,
  dependencies : [libmiketalk_dep, festival_lib, estools_dep, estbase_dep, eststring_dep])
