# SPDX-License-Identifier: LGPL-2.1-or-later
# The default face model: rendered from the synthetic subject and built into
# <build>/data/models/default at build time (so MIKETALK_DATA_DIR=<build>/data
# finds it), installed under datadir/miketalk/models/default.
# Choices below are measured in docs/optical-flow.md.

# In-between steps per viseme pair for flow concatenation (paper 5.2): 2 is
# one in-between frame, which already beats direct flow on every pair that
# moves more than 10 px (docs/optical-flow.md).
default_model_steps = 2
# Flow jobs: the bytes do not depend on them, only the build time.
default_model_jobs = 2

# miketalk-synth (tools/synth) renders the subject; without it there is no default model.
if get_option('default_model') and is_variable('miketalk_synth_exe')
subdir('sources')

default_model_files = ['manifest.ini', 'radio.phonemap', 'flows.mtfdb', 'expressions.mtfdb', 'head-mask.png',
                       'background.png']
foreach name : ['gaze-left', 'gaze-right', 'brow', 'blink']
  default_model_files += ['expr-' + name + '.png', 'expr-' + name + '-mask.png']
endforeach
foreach name : ['00-p', '01-f', '02-t', '03-w', '04-ch', '05-k', '06-i', '07-e', '08-aa', '09-uh',
                '10-x40x40', '11-oo', '12-u', '13-w-au', '14-o-ou', '15-x23']
  default_model_files += name + '.png'
endforeach

default_model = custom_target('default-model',
  input : [default_model_visemes, default_model_intermediates, radio_phonemap, default_model_expressions],
  output : default_model_files,
  command : [miketalk_model, 'build',
             '--images', '@INPUT0@',
             '--intermediates', '@INPUT1@',
             '--phonemap', '@INPUT2@',
             '--concat-min-displacement', '10',
             '--expressions', meson.current_build_dir() / 'sources',
             '--threads', default_model_jobs.to_string(),
             '@OUTDIR@'],
  build_by_default : true,
  install : true,
  install_dir : miketalk_datadir / 'models' / 'default')

# `miketalk-model verify` on the built default model, and its failure naming
# a missing model (exit 1).
test('model-verify-default', miketalk_model, args : ['verify', meson.current_build_dir()],
  depends : default_model, suite : 'tools')
test('model-verify-missing', miketalk_model, args : ['verify', meson.current_build_dir() / 'no-such-model'],
  suite : 'tools', should_fail : true)
endif
