# SPDX-License-Identifier: LGPL-2.1-or-later
# lib/flow: optical flow (OpenCV), flow concatenation (paper appendix), flow codec.
miketalk_sources += files(
  'flow_codec.cc',
  'flow_concat.cc',
  'flow_estimator.cc',
  'flow_metrics.cc',
)
