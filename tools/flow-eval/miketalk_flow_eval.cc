// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-flow-eval: the measurements behind docs/optical-flow.md.
#include <cstdio>
#include <string>

#include "common/error.h"
#include "evaluations.h"

namespace {

const char* kUsage =
    "miketalk-flow-eval COMMAND [OPTIONS]\n\n"
    "  methods  endpoint error and time of every optical-flow method on the synthetic subject\n"
    "  concat   direct flow vs flow concatenation (paper 5.2, appendix) through rendered in-betweens\n"
    "  codec    round-trip error and size of the flow encoding\n"
    "  load     load time, decode time and resident memory of a model (default: the default model)\n"
    "  model    a built model's flows against the true correspondence, per pair and per viseme\n\n"
    "'miketalk-flow-eval COMMAND --help' lists a command's options.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  std::string program = "miketalk-flow-eval " + command;
  argv[1] = program.data();
  try {
    using namespace miketalk::floweval;
    if (command == "methods") return runMethods(argc - 1, argv + 1);
    if (command == "concat") return runConcat(argc - 1, argv + 1);
    if (command == "codec") return runCodec(argc - 1, argv + 1);
    if (command == "load") return runLoad(argc - 1, argv + 1);
    if (command == "model") return runModel(argc - 1, argv + 1);
  } catch (const miketalk::Error& e) {
    std::fprintf(stderr, "miketalk-flow-eval: %s\n", e.describe().c_str());
    return 1;
  }
  std::fprintf(stderr, "miketalk-flow-eval: unknown command '%s'\n\n%s", command.c_str(), kUsage);
  return 2;
}
