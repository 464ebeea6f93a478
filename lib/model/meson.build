# lib/model: sources are appended to miketalk_sources here.
