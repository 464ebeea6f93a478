# unit tests of lib/audio
