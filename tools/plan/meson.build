# tools/plan
