# unit tests of lib/synth
