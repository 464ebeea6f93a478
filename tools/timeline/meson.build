# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/timeline: miketalk-timeline, the timeline of a label file, a text
# (festivalsrc) or a recording and its transcript (speechalign) as JSON,
# WebVTT, SRT or Rhubarb TSV/JSON (docs/speechalign.md). tools/ is configured
# before gst/, so the event reader's one source file is built in here too.
miketalk_timeline = executable('miketalk-timeline',
  files('timeline.cc', meson.project_source_root() / 'gst' / 'timeline-event.cc'),
  include_directories : include_directories('../../gst'),
  dependencies : [libmiketalk_dep, gst_dep], install : true)
