# unit tests of lib/morph
