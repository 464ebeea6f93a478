miketalk_sources += files('phone_map.cc')
