# SPDX-License-Identifier: LGPL-2.1-or-later
subdir('unit')
subdir('elements')
subdir('pipelines')
subdir('live')
subdir('soak')
subdir('recording')
if get_option('fuzzing')
  subdir('fuzz')
endif
subdir('install')
