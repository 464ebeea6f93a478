# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/synth: miketalk-synth, the synthetic subject's images and ground truth.
miketalk_synth_exe = executable('miketalk-synth',
  files('miketalk_synth.cc'),
  dependencies : [libmiketalk_dep],
  install : true)
