// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-rtsp: serves the live talking face with its voice over RTSP
// (gst-rtsp-server), one shared pipeline for every client, text in on
// standard input (one utterance a line) and optionally from a FIFO or a file.
// docs/live.md documents it. Nothing here is algorithm: it wires elements.
#include <gio/gio.h>
#include <glib-unix.h>
#include <gst/gst.h>
#include <gst/rtsp-server/rtsp-server.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <deque>
#include <string>

namespace {

struct Options {
  std::string address = "127.0.0.1";  // loopback unless asked otherwise
  int port = 8554;
  std::string path = "/face";
  std::string voice = "kal_diphone";
  std::string text_file;  // FIFO or file: read like stdin
  std::string model;      // vismorph model directory (default: its own)
  int fps = 30;
  guint latency_ms = 100;
};

struct Server {
  Options options;
  GMainLoop* loop = nullptr;
  GstElement* voice = nullptr;      // festivalsrc of the shared media, when prepared
  std::deque<std::string> waiting;  // lines read while no client watched
  guint64 spoken = 0;
};

Server g_server;

void speak(const std::string& line) {
  if (g_server.voice == nullptr) {
    // No media yet (no client): keep it for the first one.
    g_server.waiting.push_back(line);
    return;
  }
  guint64 id = 0;
  g_signal_emit_by_name(g_server.voice, "speak", line.c_str(), &id);
  guint queued = 0;
  g_object_get(g_server.voice, "queued", &queued, nullptr);
  if (id != 0) ++g_server.spoken;
  g_print("miketalk-rtsp: text %" G_GUINT64_FORMAT " queued (%u waiting)\n", id, queued);
}

// Reads lines from a channel until end of file; keeps the server running.
gboolean onInput(GIOChannel* channel, GIOCondition condition, gpointer data) {
  const char* name = static_cast<const char*>(data);
  for (;;) {
    gchar* line = nullptr;
    gsize length = 0;
    GError* error = nullptr;
    GIOStatus status = g_io_channel_read_line(channel, &line, &length, nullptr, &error);
    if (status == G_IO_STATUS_NORMAL) {
      std::string text(line, length);
      g_free(line);
      while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
      if (!text.empty()) speak(text);
      continue;
    }
    if (status == G_IO_STATUS_AGAIN) return G_SOURCE_CONTINUE;
    if (error) {
      g_printerr("miketalk-rtsp: reading %s: %s\n", name, error->message);
      g_error_free(error);
    }
    // End of file: documented, the server goes on until SIGINT/SIGTERM.
    g_print("miketalk-rtsp: end of %s; still serving (stop with Ctrl-C or SIGTERM)\n", name);
    return G_SOURCE_REMOVE;
  }
  (void)condition;
}

void watchFd(int fd, const char* name) {
  GIOChannel* channel = g_io_channel_unix_new(fd);
  g_io_channel_set_encoding(channel, nullptr, nullptr);  // bytes: festivalsrc checks UTF-8
  g_io_channel_set_flags(channel, G_IO_FLAG_NONBLOCK, nullptr);
  g_io_add_watch(channel, static_cast<GIOCondition>(G_IO_IN | G_IO_HUP | G_IO_ERR), onInput, (gpointer)name);
  g_io_channel_unref(channel);
}

void onUnprepared(GstRTSPMedia*, gpointer) {
  if (g_server.voice) gst_object_unref(g_server.voice);
  g_server.voice = nullptr;
  g_print("miketalk-rtsp: last client left; the pipeline stopped\n");
}

void onMediaConfigure(GstRTSPMediaFactory*, GstRTSPMedia* media, gpointer) {
  GstElement* bin = gst_rtsp_media_get_element(media);
  GstElement* voice = gst_bin_get_by_name(GST_BIN(bin), "voice");
  gst_object_unref(bin);
  if (g_server.voice) gst_object_unref(g_server.voice);
  g_server.voice = voice;
  g_signal_connect(media, "unprepared", G_CALLBACK(onUnprepared), nullptr);
  std::deque<std::string> lines;
  lines.swap(g_server.waiting);
  for (const std::string& l : lines) speak(l);
}

gboolean onStopSignal(gpointer) {
  g_print("miketalk-rtsp: stopping\n");
  g_main_loop_quit(g_server.loop);
  return G_SOURCE_REMOVE;
}

std::string launchLine(const Options& o) {
  std::string model = o.model.empty() ? "" : " model=\"" + o.model + "\"";
  return "( festivalsrc name=voice is-live=true voice=" + o.voice +
         " latency=" + std::to_string(o.latency_ms) + " ! vismorph name=face" + model +
         " ! video/x-raw,framerate=" + std::to_string(o.fps) +
         "/1 ! queue ! videoconvert ! video/x-raw,format=I420 ! x264enc tune=zerolatency "
         "speed-preset=ultrafast "
         "key-int-max=" +
         std::to_string(o.fps) +
         " ! rtph264pay name=pay0 pt=96 config-interval=-1 "
         "face.audio ! queue ! audioconvert ! audioresample ! audio/x-raw,rate=48000 ! opusenc ! "
         "rtpopuspay name=pay1 pt=97 )";
}

}  // namespace

int main(int argc, char** argv) {
  Options& o = g_server.options;
  gchar* address = nullptr;
  gchar* path = nullptr;
  gchar* voice = nullptr;
  gchar* text_file = nullptr;
  gchar* model = nullptr;
  gint port = o.port, fps = o.fps;
  guint latency = o.latency_ms;
  gboolean print_launch = FALSE;
  GOptionEntry entries[] = {
      {"port", 'p', 0, G_OPTION_ARG_INT, &port, "TCP port (default 8554; 0 picks a free one and prints it)",
       "N"},
      {"path", 0, 0, G_OPTION_ARG_STRING, &path, "Mount path (default /face)", "/NAME"},
      {"address", 0, 0, G_OPTION_ARG_STRING, &address,
       "Address to bind (default 127.0.0.1, loopback only; 0.0.0.0 serves every interface)", "ADDR"},
      {"voice", 0, 0, G_OPTION_ARG_STRING, &voice, "Festival voice (default kal_diphone)", "NAME"},
      {"text-file", 0, 0, G_OPTION_ARG_FILENAME, &text_file, "Also read text lines from this FIFO or file",
       "PATH"},
      {"model", 0, 0, G_OPTION_ARG_FILENAME, &model, "Face model directory (default: vismorph's)", "DIR"},
      {"fps", 0, 0, G_OPTION_ARG_INT, &fps, "Video frame rate (default 30)", "N"},
      {"latency", 0, 0, G_OPTION_ARG_INT, &latency, "festivalsrc synthesis budget in ms (default 100)", "MS"},
      {"print-launch", 0, 0, G_OPTION_ARG_NONE, &print_launch, "Print the media pipeline and exit", nullptr},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* context = g_option_context_new("- serve the live MikeTalk face over RTSP");
  g_option_context_set_description(
      context,
      "Text comes on standard input, one utterance a line. When standard input ends "
      "the server keeps serving until SIGINT or SIGTERM, then exits with status 0.");
  g_option_context_add_main_entries(context, entries, nullptr);
  g_option_context_add_group(context, gst_init_get_option_group());
  GError* error = nullptr;
  if (!g_option_context_parse(context, &argc, &argv, &error)) {
    g_printerr("miketalk-rtsp: %s\n", error->message);
    return 2;
  }
  g_option_context_free(context);
  if (address) o.address = address;
  if (path) o.path = path;
  if (voice) o.voice = voice;
  if (text_file) o.text_file = text_file;
  if (model) o.model = model;
  o.port = port;
  o.fps = fps;
  o.latency_ms = latency;
  if (o.port < 0 || o.port > 65535) {
    g_printerr("miketalk-rtsp: --port %d is not a TCP port; use 0..65535 (0 picks a free one).\n", o.port);
    return 2;
  }
  if (o.path.empty() || o.path[0] != '/') {
    g_printerr("miketalk-rtsp: --path \"%s\" must start with '/', e.g. /face.\n", o.path.c_str());
    return 2;
  }
  if (o.fps < 1 || o.fps > 120) {
    g_printerr("miketalk-rtsp: --fps %d is out of range; use 1..120.\n", o.fps);
    return 2;
  }
  if (print_launch) {
    g_print("%s\n", launchLine(o).c_str());
    return 0;
  }

  g_server.loop = g_main_loop_new(nullptr, FALSE);
  GstRTSPServer* server = gst_rtsp_server_new();
  gst_rtsp_server_set_address(server, o.address.c_str());
  gst_rtsp_server_set_service(server, std::to_string(o.port).c_str());
  GstRTSPMediaFactory* factory = gst_rtsp_media_factory_new();
  gst_rtsp_media_factory_set_launch(factory, launchLine(o).c_str());
  gst_rtsp_media_factory_set_shared(factory, TRUE);  // one pipeline, every client
  g_signal_connect(factory, "media-configure", G_CALLBACK(onMediaConfigure), nullptr);
  GstRTSPMountPoints* mounts = gst_rtsp_server_get_mount_points(server);
  gst_rtsp_mount_points_add_factory(mounts, o.path.c_str(), factory);
  g_object_unref(mounts);

  GSource* source = gst_rtsp_server_create_source(server, nullptr, &error);
  if (source == nullptr) {
    g_printerr("miketalk-rtsp: cannot listen on %s port %d: %s. Pick another --port (0 picks a free one).\n",
               o.address.c_str(), o.port, error ? error->message : "unknown error");
    return 1;
  }
  g_source_attach(source, nullptr);
  g_source_unref(source);
  int bound = gst_rtsp_server_get_bound_port(server);
  g_print("miketalk-rtsp: serving rtsp://%s:%d%s\n", o.address.c_str(), bound, o.path.c_str());

  watchFd(STDIN_FILENO, "standard input");
  if (!o.text_file.empty()) {
    // O_RDWR keeps a FIFO open (and readable) when its writers come and go.
    int fd = open(o.text_file.c_str(), O_RDWR | O_NONBLOCK);
    if (fd < 0) fd = open(o.text_file.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd < 0) {
      g_printerr("miketalk-rtsp: cannot open --text-file %s: %s\n", o.text_file.c_str(), g_strerror(errno));
      return 1;
    }
    watchFd(fd, "the text file");
  }
  g_unix_signal_add(SIGINT, onStopSignal, nullptr);
  g_unix_signal_add(SIGTERM, onStopSignal, nullptr);
  g_main_loop_run(g_server.loop);

  // The media (and the voice in it) may still be playing: the process ends
  // with it, so the voice's reference is not dropped here.
  g_object_unref(server);
  g_main_loop_unref(g_server.loop);
  return 0;
}
