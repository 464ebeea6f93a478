// SPDX-License-Identifier: LGPL-2.1-or-later
/* subtitles: embed a live festivalsrc in a C program.
 *
 * Builds `festivalsrc is-live=true ! audioconvert ! <sink>`, speaks each
 * command-line argument while the pipeline plays, reads the word timings of
 * every miketalk/utterance message on the bus and prints each word when the
 * pipeline clock reaches it, then stops cleanly once the last text has been
 * spoken (its miketalk/speak-end message). docs/live.md walks through it.
 *
 *   subtitles [--audio] "Hello there." "A second sentence."
 *
 * Without --audio it plays into `fakesink sync=true` (same timing, no sound
 * card needed). Output: one line per word, "<running time in s> <word>".
 */
#include <gst/gst.h>
#include <stdio.h>
#include <string.h>

typedef struct {
  GstElement *pipeline;
  GMainLoop *loop;
  GQueue words;        /* Word*, in order of their start */
  guint64 last_id;     /* id of the last text we queued */
  gboolean last_ended; /* its speak-end arrived */
} App;

typedef struct {
  GstClockTime at; /* running time of the word's first phone */
  gchar *text;
} Word;

static GstClockTime running_time_now (GstElement *pipeline) {
  GstClock *clock = gst_element_get_clock (pipeline);
  if (clock == NULL) return 0;
  GstClockTime now = gst_clock_get_time (clock);
  gst_object_unref (clock);
  GstClockTime base = gst_element_get_base_time (pipeline);
  return now > base ? now - base : 0;
}

/* In live mode an utterance's stream-start is the running time of its first
 * sample; word times are relative to it (docs/timeline-event.md). */
static void queue_words (App *app, const GstStructure *s) {
  guint64 start = 0;
  gst_structure_get_uint64 (s, "stream-start", &start);
  const GValue *texts = gst_structure_get_value (s, "word-texts");
  const GValue *starts = gst_structure_get_value (s, "word-starts");
  for (guint i = 0; texts && starts && i < gst_value_array_get_size (texts); i++) {
    Word *w = g_new0 (Word, 1);
    w->text = g_value_dup_string (gst_value_array_get_value (texts, i));
    w->at = start + (GstClockTime) g_value_get_int64 (gst_value_array_get_value (starts, i));
    g_queue_push_tail (&app->words, w);
  }
}

static gboolean print_due_words (gpointer data) {
  App *app = data;
  GstClockTime now = running_time_now (app->pipeline);
  Word *w;
  while ((w = g_queue_peek_head (&app->words)) != NULL && w->at <= now) {
    g_queue_pop_head (&app->words);
    printf ("%.3f %s\n", (double) w->at / GST_SECOND, w->text);
    fflush (stdout);
    g_free (w->text);
    g_free (w);
  }
  if (app->last_ended && g_queue_is_empty (&app->words)) {
    g_main_loop_quit (app->loop);
    return G_SOURCE_REMOVE;
  }
  return G_SOURCE_CONTINUE;
}

static gboolean on_bus (GstBus *bus, GstMessage *msg, gpointer data) {
  App *app = data;
  (void) bus;
  if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
    GError *err = NULL;
    gst_message_parse_error (msg, &err, NULL);
    fprintf (stderr, "error: %s\n", err->message);
    g_error_free (err);
    g_main_loop_quit (app->loop);
  } else if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ELEMENT) {
    const GstStructure *s = gst_message_get_structure (msg);
    if (gst_structure_has_name (s, "miketalk/utterance")) {
      queue_words (app, s);
    } else if (gst_structure_has_name (s, "miketalk/speak-end")) {
      guint64 id = 0;
      gst_structure_get_uint64 (s, "id", &id);
      if (id == app->last_id) app->last_ended = TRUE;
    }
  }
  return G_SOURCE_CONTINUE;
}

int main (int argc, char **argv) {
  gst_init (&argc, &argv);
  gboolean audio = FALSE;
  int first = 1;
  if (argc > 1 && strcmp (argv[1], "--audio") == 0) {
    audio = TRUE;
    first = 2;
  }
  if (first >= argc) {
    fprintf (stderr, "usage: %s [--audio] TEXT...\n", argv[0]);
    return 2;
  }
  App app = { 0 };
  g_queue_init (&app.words);
  GError *error = NULL;
  app.pipeline = gst_parse_launch (audio ? "festivalsrc name=voice is-live=true voice=kal_diphone ! audioconvert ! "
                                           "audioresample ! autoaudiosink"
                                         : "festivalsrc name=voice is-live=true voice=kal_diphone ! audioconvert ! "
                                           "fakesink sync=true",
                                   &error);
  if (app.pipeline == NULL) {
    fprintf (stderr, "error: %s\n", error->message);
    return 1;
  }
  app.loop = g_main_loop_new (NULL, FALSE);
  GstBus *bus = gst_element_get_bus (app.pipeline);
  gst_bus_add_watch (bus, on_bus, &app);
  gst_object_unref (bus);

  if (gst_element_set_state (app.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    fprintf (stderr, "error: the pipeline would not play\n");
    return 1;
  }
  /* Speak while playing: each text is queued and spoken in order. */
  GstElement *voice = gst_bin_get_by_name (GST_BIN (app.pipeline), "voice");
  for (int i = first; i < argc; i++) {
    guint64 id = 0;
    g_signal_emit_by_name (voice, "speak", argv[i], &id);
    if (id != 0) app.last_id = id;
  }
  gst_object_unref (voice);
  if (app.last_id == 0) app.last_ended = TRUE; /* nothing to say */
  g_timeout_add (10, print_due_words, &app);
  g_main_loop_run (app.loop);

  gst_element_set_state (app.pipeline, GST_STATE_NULL);
  gst_object_unref (app.pipeline);
  g_main_loop_unref (app.loop);
  return 0;
}
