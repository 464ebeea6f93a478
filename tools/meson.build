# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/: command-line programs over libmiketalk, one folder each.
subdir('synth')      # miketalk-synth: the synthetic subject (viseme images, ground truth, contact sheet)
subdir('model')      # miketalk-model: build / info / verify face models
subdir('flow-eval')  # miketalk-flow-eval: optical-flow methods and concatenation against ground truth, load benchmark
subdir('bench')      # miketalk-bench: morph benchmark, morph quality table, Figure-7 picture
subdir('plan')       # miketalk-plan: frame plan of an utterance, as a table and a picture
subdir('coart')      # miketalk-coart: coarticulation weights on a frame grid, over-articulation measures
subdir('tts')        # miketalk-tts-bench: synthesis real-time factor and first-buffer latency
subdir('rtsp')       # miketalk-rtsp: the live face with its voice over RTSP
subdir('align-bench')  # miketalk-align-speed and align_bench.py: forced-alignment speed and accuracy
subdir('timeline')   # miketalk-timeline: label-file timelines as JSON, WebVTT, SRT, Rhubarb TSV/JSON
subdir('face')       # miketalk-face-stats: the living face's blinks, glances, brows and head motion, measured
subdir('recording-truth')  # miketalk-recording-truth: synthetic recordings with truth, from-video's measures
