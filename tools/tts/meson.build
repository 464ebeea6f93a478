# tools/tts: miketalk-tts-bench, synthesis real-time factor of each installed
# voice and PLAYING-to-first-buffer latency, measured through festivalsrc
# (run it in `meson devenv`, which puts the plugin on GST_PLUGIN_PATH).
# It deliberately does not link libmiketalk_tts: a second Festival in the
# process would share speech_tools' Scheme globals with the plugin's.
executable('miketalk-tts-bench', files('tts_bench.cc'),
  dependencies : [gst_dep],
  install : true)
