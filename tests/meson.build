subdir('unit')
subdir('elements')
subdir('pipelines')
