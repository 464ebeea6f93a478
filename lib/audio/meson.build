# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/audio: segment time-stretching (SoundTouch), pitch kept, exact lengths.
miketalk_sources += files('segment_stretcher.cc', 'splice.cc')
miketalk_deps += soundtouch_dep
