// SPDX-License-Identifier: LGPL-2.1-or-later
// The sub-commands of miketalk-flow-eval, one file each.
#pragma once

namespace miketalk::floweval {

int runMethods(int argc, char** argv);  // optical-flow methods against ground truth
int runConcat(int argc, char** argv);   // direct vs concatenated vs mixed flow
int runCodec(int argc, char** argv);    // round-trip error and size of the flow codec
int runLoad(int argc, char** argv);     // cold load, decode time and resident memory of a model
int runModel(int argc, char** argv);    // a built model's flows against the true correspondence

}  // namespace miketalk::floweval
