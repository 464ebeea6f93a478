// SPDX-License-Identifier: LGPL-2.1-or-later
// Loading the plugin and inspecting festivalsrc starts no Festival: no
// festival-engine thread, no miketalk-festival-helper process (what
// gst-inspect-1.0 and the registry scanner do, and every vismorph-only
// process). Festival starts when a festivalsrc first leaves NULL. Its own
// process: nothing else may have started the engine before.
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glib.h>
#include <glib/gstdio.h>

namespace {

std::vector<std::string> taskDirs() {
  std::vector<std::string> out;
  GDir* d = g_dir_open("/proc/self/task", 0, nullptr);
  while (const gchar* name = d ? g_dir_read_name(d) : nullptr)
    out.push_back(std::string("/proc/self/task/") + name);
  if (d) g_dir_close(d);
  return out;
}

std::string firstLine(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return line;
}

bool threadNamed(const std::string& name) {
  for (const std::string& t : taskDirs())
    if (firstLine(t + "/comm") == name) return true;
  return false;
}

// The names of this process's child processes.
std::vector<std::string> children() {
  std::vector<std::string> out;
  for (const std::string& t : taskDirs()) {
    std::istringstream pids(firstLine(t + "/children"));
    std::string pid;
    while (pids >> pid) out.push_back(firstLine("/proc/" + pid + "/comm"));
  }
  return out;
}

}  // namespace

TEST(FestivalSrcPluginLoad, InspectingTheClassStartsNoFestivalLeavingNullDoes) {
  gst_init(nullptr, nullptr);
  // Any thread the engine starts shows (its own worker was unnamed once).
  const size_t threads = taskDirs().size();
  GstElementFactory* factory = gst_element_factory_find("festivalsrc");
  ASSERT_NE(factory, nullptr);
  GstPluginFeature* loaded = gst_plugin_feature_load(GST_PLUGIN_FEATURE(factory));
  ASSERT_NE(loaded, nullptr);
  GType type = gst_element_factory_get_element_type(GST_ELEMENT_FACTORY(loaded));
  gpointer klass = g_type_class_ref(type);
  guint n = 0;
  GParamSpec** specs = g_object_class_list_properties(G_OBJECT_CLASS(klass), &n);
  GParamSpec* voice = g_object_class_find_property(G_OBJECT_CLASS(klass), "voice");
  ASSERT_NE(voice, nullptr);
  EXPECT_STREQ(G_PARAM_SPEC_STRING(voice)->default_value, "auto");
  g_free(specs);

  GstElement* src = gst_element_factory_make("festivalsrc", nullptr);
  ASSERT_NE(src, nullptr);
  gchar* voices = nullptr;
  g_object_get(src, "voices", &voices, nullptr);
  EXPECT_STREQ(voices, "cmu_us_slt_arctic_hts,kal_diphone");  // from the voice directories
  g_free(voices);

  EXPECT_EQ(taskDirs().size(), threads);
  EXPECT_FALSE(threadNamed("festival-engine"));
  EXPECT_EQ(children(), std::vector<std::string>());

  // Leaving NULL starts it (so the checks above can fail). festivalsrc says
  // on its bus when the helper is up (miketalk/festival-ready): by then the
  // worker has named itself and spawned the helper (comm is cut to 15
  // characters). No wait on the OS: a hang is the test runner's timeout.
  GstBus* bus = gst_bus_new();
  gst_element_set_bus(src, bus);
  ASSERT_EQ(gst_element_set_state(src, GST_STATE_READY), GST_STATE_CHANGE_SUCCESS);
  GstMessage* ready = gst_bus_timed_pop_filtered(bus, GST_CLOCK_TIME_NONE,
                                                 GstMessageType(GST_MESSAGE_ELEMENT | GST_MESSAGE_ERROR));
  ASSERT_EQ(GST_MESSAGE_TYPE(ready), GST_MESSAGE_ELEMENT);
  EXPECT_TRUE(gst_message_has_name(ready, "miketalk/festival-ready"));
  EXPECT_STREQ(gst_structure_get_string(gst_message_get_structure(ready), "voices"),
               "cmu_us_slt_arctic_hts,kal_diphone");
  EXPECT_EQ(GST_MESSAGE_SRC(ready), GST_OBJECT(src));
  gst_message_unref(ready);
  EXPECT_TRUE(threadNamed("festival-engine"));
  EXPECT_EQ(children(), std::vector<std::string>{"miketalk-festiv"});

  EXPECT_EQ(gst_element_set_state(src, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  gst_bus_set_flushing(bus, TRUE);
  gst_object_unref(bus);
  gst_object_unref(src);
  g_type_class_unref(klass);
  gst_object_unref(loaded);
  gst_object_unref(factory);
}
