# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/align: label-file readers and the label timeline on a stream's sample
# grid (docs/speechalign.md). JSON formats go through json-glib.
json_glib_dep = dependency('json-glib-1.0', version : '>= 1.6')
miketalk_sources += files('decimal_time.cc', 'label_phones.cc', 'label_parse.cc', 'textgrid_reader.cc',
  'htk_lab_reader.cc', 'audacity_reader.cc', 'festival_segs_reader.cc', 'rhubarb_tsv_reader.cc',
  'json_input.cc', 'json_label_readers.cc', 'label_formats.cc', 'label_timeline.cc', 'timeline_writers.cc')
miketalk_deps += [json_glib_dep]

# Forced alignment with PocketSphinx (Debian 12: 0.8+5prealpha, libpocketsphinx-dev, pocketsphinx-en-us).
pocketsphinx_dep = dependency('pocketsphinx')
miketalk_sources += files('sphinx_aligner.cc', 'pause_finder.cc', 'text_cut.cc')
# Forced alignment by time warping against Festival's rendering (docs/speechalign.md).
miketalk_sources += files('dtw_core.cc', 'dtw_features.cc', 'dtw_timeline.cc')
# (dtw_aligner.cc, which renders through FestivalEngine, is built in lib/meson.build after lib/tts.)
miketalk_deps += [pocketsphinx_dep]
