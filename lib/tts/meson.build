# lib/tts: FestivalEngine (its own static library, libmiketalk_tts).
