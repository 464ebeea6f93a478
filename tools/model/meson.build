# tools/model
