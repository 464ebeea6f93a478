# tools/synth
