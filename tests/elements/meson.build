# SPDX-License-Identifier: LGPL-2.1-or-later
# GstHarness tests of the elements, one folder per element.
element_test_env = environment()
element_test_env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
element_test_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
element_test_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'registry.bin')
element_test_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
element_test_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
subdir('festivalsrc')
subdir('vismorph')
subdir('speechalign')
