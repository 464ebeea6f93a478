# real pipelines, decoded and checked
