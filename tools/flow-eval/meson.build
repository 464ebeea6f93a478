# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/flow-eval: miketalk-flow-eval, the measurements of docs/optical-flow.md.
miketalk_flow_eval = executable('miketalk-flow-eval',
  files('eval_codec.cc', 'eval_concat.cc', 'eval_load.cc', 'eval_methods.cc', 'eval_model.cc',
        'ground_truth.cc',
        'miketalk_flow_eval.cc'),
  dependencies : [libmiketalk_dep],
  install : true)
