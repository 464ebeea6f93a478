# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/tts: miketalk-tts-bench, synthesis real-time factor of each installed
# voice and PLAYING-to-first-buffer latency, measured through festivalsrc
# (run it in `meson devenv`, which puts the plugin on GST_PLUGIN_PATH).
# It goes through the element, as applications do (Festival itself runs in
# miketalk-festival-helper, docs/festivalsrc.md).
executable('miketalk-tts-bench', files('tts_bench.cc'),
  dependencies : [gst_dep],
  install : true)
