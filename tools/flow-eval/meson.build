# tools/flow-eval
