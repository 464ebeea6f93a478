# GstHarness tests of festivalsrc
