# SPDX-License-Identifier: LGPL-2.1-or-later
# The only system plugins the soak tests use (fakesink and the leaks tracer),
# copied into this folder so that the tests run with no system plugin path.
# With the system path, a build with no registry cache yet scans every
# installed plugin inside the test process (GST_REGISTRY_FORK=no, which the
# sanitizer build needs), and the libraries those plugins pull in (OpenNI2's
# drivers, fontconfig) leak at load: LeakSanitizer aborted the soak test at
# exit on its first run in a fresh build, and passed once the cache existed.
gst_pluginsdir = gst_dep.get_variable(pkgconfig : 'pluginsdir')
foreach plugin : ['libgstcoreelements.so', 'libgstcoretracers.so']
  configure_file(input : gst_pluginsdir / plugin, output : plugin, copy : true)
endforeach
soak_plugin_dir = meson.current_build_dir()
