// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/expression_layers.h"

#include "model/face_model.h"

namespace miketalk {

const std::vector<std::string>& knownExpressions() {
  static const std::vector<std::string> names = {kExpressionGazeLeft, kExpressionGazeRight, kExpressionBrow,
                                                 kExpressionBlink};
  return names;
}

const ExpressionLayer* ExpressionLayers::find(const std::string& name) const {
  for (const auto& l : layers)
    if (l.name == name) return &l;
  return nullptr;
}

const ExpressionLayers& FaceModel::expressions() const {
  static const ExpressionLayers none;
  return none;
}

}  // namespace miketalk
