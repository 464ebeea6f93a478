# GstHarness tests of vismorph
