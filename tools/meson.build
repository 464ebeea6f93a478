# tools/: command-line programs over libmiketalk, one folder each.
subdir('synth')   # miketalk-synth: the synthetic subject (viseme images, ground truth, contact sheet)
subdir('model')   # miketalk-model: build / info / verify face models
subdir('bench')   # miketalk-bench: morph and pipeline benchmarks, quality tables, figures
subdir('tts')     # miketalk-tts-bench: synthesis real-time factor and first-buffer latency
