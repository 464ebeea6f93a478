miketalk_sources += files('error.cc', 'data_dir.cc', 'regular_file.cc')
