# unit tests of lib/flow
