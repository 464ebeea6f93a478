# unit tests of lib/tts
