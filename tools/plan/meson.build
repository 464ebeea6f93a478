# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/plan: miketalk-plan, the frame plan of an utterance as a table and a picture.
miketalk_plan = executable('miketalk-plan',
  files('miketalk_plan.cc', 'plan_picture.cc', 'weights_picture.cc', 'coart_report.cc', 'contact_sheet.cc', 'wav_file.cc', 'motion_report.cc'),
  dependencies : [libmiketalk_dep],
  install : true)

if get_option('tests').allowed()
  plan_tool_env = environment()
  plan_tool_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
  # The examples are Festival 2.5 kal_diphone output (docs/lip-sync.md).
  test('tool-plan-timeline', miketalk_plan,
    args : [files('examples/hello-world.timeline'), '--max-disp', '10', '--frames'],
    depends : [radio_phonemap, radio_dominance], env : plan_tool_env, suite : 'tools')
  test('tool-plan-labels', miketalk_plan,
    args : ['--labels', '--rate', '16000', '--samples', '43681', files('examples/my-name-is-mike.lab'),
            '--max-disp-file', files('examples/toy.maxdisp')],
    depends : [radio_phonemap, radio_dominance], env : plan_tool_env, suite : 'tools')
  test('tool-plan-bad-input', miketalk_plan,
    args : [files('examples/hello-world.lab'), '--max-displacement', '0'],
    depends : [radio_phonemap, radio_dominance], env : plan_tool_env, suite : 'tools', should_fail : true)
endif
