# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/model: miketalk-model (build / info / verify face models)
miketalk_model = executable('miketalk-model', files('miketalk_model.cc'),
  dependencies : [libmiketalk_dep],
  install : true)
