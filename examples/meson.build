# SPDX-License-Identifier: LGPL-2.1-or-later
# Embedding examples (docs/live.md): the same subtitle program in C and in
# Python (GObject introspection). tests/live runs both and checks their output.
add_languages('c', native : false)
subtitles_example = executable('subtitles', files('subtitles.c'), dependencies : [gst_dep])
subtitles_py = files('subtitles.py')
