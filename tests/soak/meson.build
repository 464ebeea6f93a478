# SPDX-License-Identifier: LGPL-2.1-or-later
# Soak and concurrency tests of festivalsrc ! vismorph in one process
# (docs/testing.md): cycles, four pipelines in four threads, seeks, EOS,
# state changes and unlinking mid-utterance. They need the default model.
if is_variable('default_model') or not get_option('default_model')
  subdir('plugins')
  soak_vars = {
    # The plugin, fakesink and the leaks tracer, and no other (plugins/meson.build).
    'GST_PLUGIN_PATH': meson.project_build_root() / 'gst' + ':' + soak_plugin_dir,
    'GST_PLUGIN_SYSTEM_PATH_1_0': '',
    'GST_REGISTRY_1_0': meson.current_build_dir() / 'registry.bin',
    # In-process registry scan: the sanitizer build's plugin cannot be loaded
    # by the uninstrumented gst-plugin-scanner.
    'GST_REGISTRY_FORK': 'no',
    'MIKETALK_DATA_DIR': meson.project_build_root() / 'data',
    'MIKETALK_FESTIVAL_HELPER': festival_helper.full_path(),
    # glibc raises its mmap threshold (up to 32 MiB) each time a large
    # mmapped block is freed, so after the first cycle the model's large
    # buffers (viseme images, expression layers: ~15 MB) come from the heap
    # and stay resident when freed: +38 MB once, flat from cycle 10 to 50,
    # no leak. A fixed threshold keeps them mmapped and returned, so the RSS
    # bound measures what is really kept (measured: +3.7 MB over 25 cycles).
    'MALLOC_MMAP_THRESHOLD_': '131072',
  }
  soak_env = environment(soak_vars)
  soak_depends = [gstmiketalk]
  if is_variable('default_model')
    soak_depends += default_model
  endif
  test_soak = executable('test-soak', files('test_soak.cc', 'soak_pipeline.cc'),
    dependencies : [gst_dep, dependency('gtest', main : false)])
  # The 25-cycle suite took 490-492 s at load 12-15 plus two busy loops
  # (docs/testing.md): more than half of the 900 s it had.
  test('soak', test_soak, env : soak_env, depends : soak_depends, suite : 'soak', protocol : 'gtest',
       timeout : 1800, is_parallel : false)
  soak_1000_env = environment(soak_vars + {'MIKETALK_SOAK_CYCLES': '1000'})
  benchmark('soak-1000', test_soak, args : ['--gtest_filter=Soak.Cycles*'], env : soak_1000_env,
            depends : soak_depends, timeout : 7200)
endif

# Preloaded into the element tests by scripts/ci-sanitize's leaks pass.
leak_check_preload = shared_module('leak-check-preload', files('leak_check_preload.cc'),
  dependencies : [gst_dep, cxx.find_library('dl', required : false)])
