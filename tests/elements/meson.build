# GstHarness tests of the elements
