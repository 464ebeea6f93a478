# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/coart: miketalk-coart, coarticulation sampled on a frame grid and its over-articulation measures.
miketalk_coart = executable('miketalk-coart',
  files('miketalk_coart.cc'),
  dependencies : [libmiketalk_dep],
  install : true)

if get_option('tests').allowed()
  coart_tool_env = environment()
  coart_tool_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
  test('tool-coart-labels', miketalk_coart,
    args : [files('../plan/examples/my-name-is-mike.lab')],
    depends : [radio_phonemap, radio_dominance], env : coart_tool_env, suite : 'tools')
endif
