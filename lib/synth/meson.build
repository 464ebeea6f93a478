# lib/synth: sources are appended to miketalk_sources here.
