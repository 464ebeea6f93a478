# SPDX-License-Identifier: LGPL-2.1-or-later
# The default model's sources, rendered from the synthetic subject into
# <build>/data/models/default/sources: the 16 viseme images (visemes.txt) and
# the in-between frames of every viseme pair (intermediates.txt).
default_model_visemes = custom_target('default-model-visemes',
  output : 'visemes.txt',
  command : [miketalk_synth_exe, 'visemes', '@OUTDIR@'],
  build_by_default : true)

default_model_intermediates = custom_target('default-model-intermediates',
  input : default_model_visemes,
  output : 'intermediates.txt',
  command : [miketalk_synth_exe, 'intermediates', '@INPUT@', default_model_steps.to_string(), '@OUTPUT@'],
  depends : miketalk_synth_exe,
  build_by_default : true)

# The expression layers (blink, brow, gaze-left, gaze-right with their masks,
# the head's matte and the background), for `miketalk-model build --expressions`.
default_model_expression_files = []
foreach name : ['blink', 'brow', 'gaze-left', 'gaze-right']
  default_model_expression_files += [name + '.png', name + '-mask.png', name + '-1.png', name + '-2.png',
                                     name + '-3.png']
endforeach
default_model_expressions = custom_target('default-model-expressions',
  output : default_model_expression_files + ['head-mask.png', 'background.png'],
  command : [miketalk_synth_exe, 'expressions', '@OUTDIR@'],
  build_by_default : true)
