# SPDX-License-Identifier: LGPL-2.1-or-later
# libFuzzer harnesses of everything that parses outside input (docs/testing.md).
# Built with -Dfuzzing=true by clang only; scripts/ci-sanitize builds them in
# the sanitizer build (address,undefined, library code compiled with
# -fsanitize=fuzzer-no-link for coverage) and runs each for a bounded number
# of inputs. Each harness also replays its corpus (seeds and every input that
# once crashed it) as an ordinary test of the suite 'fuzz'.
if cxx.get_id() != 'clang'
  error('-Dfuzzing=true needs clang: configure with CC=clang CXX=clang++ (docs/testing.md)')
endif

fuzz_env = environment()
fuzz_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')

fuzzers = {
  'manifest': [files('fuzz_manifest.cc'), [libmiketalk_dep]],
  'model_loader': [files('fuzz_model_loader.cc'), [libmiketalk_dep]],
  'flow_database': [files('fuzz_flow_database.cc'), [libmiketalk_dep]],
  'phone_map': [files('fuzz_phone_map.cc'), [libmiketalk_dep]],
  'timeline_event': [files('fuzz_timeline_event.cc'), [timeline_event_dep, gst_dep]],
  'timed_text': [files('fuzz_timed_text.cc'), [libmiketalk_tts_dep]],
  'label_files': [files('fuzz_label_files.cc'), [libmiketalk_dep]],
}

fuzz_executables = {}
foreach name, f : fuzzers
  exe = executable('fuzz_' + name, f[0],
    dependencies : f[1],
    cpp_args : ['-fsanitize=fuzzer'],
    link_args : ['-fsanitize=fuzzer'])
  fuzz_executables += {name: exe}
  # Replays every committed input once (-runs=0 runs the corpus and stops).
  test('fuzz-' + name + '-corpus', exe,
    args : ['-runs=0', meson.current_source_dir() / 'corpus' / name],
    env : fuzz_env, suite : 'fuzz', timeout : 300)
endforeach
