# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/timeline: miketalk-timeline, a label file's timeline as JSON, WebVTT,
# SRT or Rhubarb TSV/JSON (docs/speechalign.md).
miketalk_timeline = executable('miketalk-timeline', files('timeline.cc'), dependencies : [libmiketalk_dep],
  install : true)
