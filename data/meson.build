subdir('phonemaps')
