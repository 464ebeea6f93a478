# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/bench: miketalk-bench (morph speed, morph quality table, Figure-7 picture; docs/morph.md)
miketalk_bench = executable('miketalk-bench',
  files('main.cc', 'bench_args.cc', 'morph_speed.cc', 'quality.cc', 'figure7.cc', 'multiway.cc',
    'multiway_references.cc', 'shutter_quality.cc', 'expressions.cc', 'head_motion.cc',
    'living_face.cc', 'bench_model.cc'),
  dependencies : [libmiketalk_dep],
  install : true)
