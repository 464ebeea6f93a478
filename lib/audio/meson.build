# lib/audio: sources are appended to miketalk_sources here.
