# lib/timeline: sources are appended to miketalk_sources here.
