# SPDX-License-Identifier: LGPL-2.1-or-later
miketalk_sources += files('error.cc', 'data_dir.cc', 'regular_file.cc', 'ordered_stages.cc')
