// SPDX-License-Identifier: LGPL-2.1-or-later
// LD_PRELOAD into a test program run with GST_TRACERS=leaks: when the
// program exits, every GstObject and GstMiniObject the leaks tracer still
// counts alive is printed and the exit status becomes 1. Test programs that
// never call gst_deinit() (gtest_main) are checked this way without a change
// to them; programs that call gst_deinit() are checked just before it
// (scripts/ci-sanitize runs the element tests under it).
#include <gst/gst.h>
#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <vector>

namespace {

std::vector<GstStructure*>& keptReports() {
  static std::vector<GstStructure*>* reports = new std::vector<GstStructure*>();
  return *reports;
}

bool checked = false;

void checkLeaks() {
  if (checked || !gst_is_initialized()) return;
  checked = true;
  // The registry's plugin scanner inherits the preload; it is GStreamer's.
  if (std::strcmp(program_invocation_short_name, "gst-plugin-scanner") == 0) return;
  // A stopped and joined pad task is still referenced by the pool thread that
  // ran it until that thread's function returns, which can be after the join:
  // wait for the pool (seen: one GstTask alive at exit in 1 of 6 runs).
  gst_task_cleanup_all();
  GList* tracers = gst_tracing_get_active_tracers();
  bool found = false;
  guint leaked = 0;
  for (GList* l = tracers; l != nullptr; l = l->next) {
    if (std::strcmp(G_OBJECT_TYPE_NAME(l->data), "GstLeaksTracer") != 0) continue;
    found = true;
    GstStructure* live = nullptr;
    g_signal_emit_by_name(l->data, "get-live-objects", &live);
    const GValue* list = live != nullptr ? gst_structure_get_value(live, "live-objects-list") : nullptr;
    const guint alive = list != nullptr ? gst_value_list_get_size(list) : 0;
    for (guint k = 0; k < alive; ++k) {
      const GstStructure* object = gst_value_get_structure(gst_value_list_get_value(list, k));
      // Plugins and features a test registers itself (gst_element_register)
      // belong to the registry, which lives until gst_deinit().
      const GValue* value = gst_structure_get_value(object, "object");
      if (value != nullptr && (g_type_is_a(G_VALUE_TYPE(value), GST_TYPE_PLUGIN_FEATURE) ||
                               g_type_is_a(G_VALUE_TYPE(value), GST_TYPE_PLUGIN))) {
        continue;
      }
      ++leaked;
      gchar* text = gst_structure_to_string(object);
      std::fprintf(stderr, "leak-check: alive at exit: %s\n", text);
      g_free(text);
    }
    // Not freed: GStreamer 1.22's leaks tracer puts the objects into the
    // structure without taking a reference, so freeing it would unref (and
    // destroy) live objects. Kept reachable so that LeakSanitizer does not
    // count it either.
    if (live != nullptr) keptReports().push_back(live);
  }
  g_list_free_full(tracers, gst_object_unref);
  if (!found) {
    std::fprintf(stderr, "leak-check: the leaks tracer is not active (set GST_TRACERS=leaks)\n");
    _exit(1);
  }
  if (leaked > 0) {
    std::fprintf(stderr, "leak-check: %u object(s) alive at exit\n", leaked);
    _exit(1);
  }
  std::fprintf(stderr, "leak-check: no object alive at exit\n");
}

__attribute__((constructor)) void registerLeakCheck() { std::atexit(checkLeaks); }

}  // namespace

// A program that calls gst_deinit() itself is checked just before it: after
// it, the tracer is gone.
extern "C" void gst_deinit(void) {
  checkLeaks();
  using Deinit = void (*)();
  auto real = reinterpret_cast<Deinit>(dlsym(RTLD_NEXT, "gst_deinit"));
  if (real != nullptr) real();
}
