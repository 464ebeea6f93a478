# lib/flow: sources are appended to miketalk_sources here.
