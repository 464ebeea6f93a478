# unit tests of lib/timeline
