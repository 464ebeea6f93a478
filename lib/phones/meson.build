# SPDX-License-Identifier: LGPL-2.1-or-later
miketalk_sources += files('phone_map.cc')
