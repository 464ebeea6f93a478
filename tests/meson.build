subdir('unit')
subdir('elements')
subdir('pipelines')
subdir('live')
