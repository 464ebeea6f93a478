# lib/morph: sources are appended to miketalk_sources here.
