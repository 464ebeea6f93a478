# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/face: miketalk-face-stats, what the living face's planner (lib/face) does over live silence and over
# a text spoken by Festival: blinks, glances, brow raises per accented word, the largest head motion
# (docs/living-face.md). Run it in `meson devenv` (it needs the Festival helper).
executable('miketalk-face-stats', files('miketalk_face_stats.cc'),
  dependencies : [libmiketalk_tts_dep, opencv_dep],
  install : true)
