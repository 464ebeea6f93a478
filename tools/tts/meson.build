# tools/tts
