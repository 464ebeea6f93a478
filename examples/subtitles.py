#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""subtitles.py: embed a live festivalsrc from Python (GObject introspection).

The same program as subtitles.c: builds `festivalsrc is-live=true !
audioconvert ! <sink>`, speaks each argument while playing, prints each word
of the miketalk/utterance bus messages when the pipeline clock reaches it
("<running time in s> <word>"), and stops once the last text's
miketalk/speak-end message has come. docs/live.md walks through it.

    /usr/bin/python3 subtitles.py [--audio] "Hello there." "A second sentence."
"""
import sys
import warnings

import gi

gi.require_version("Gst", "1.0")
from gi.repository import GLib, Gst  # noqa: E402


def array_field(structure, name):
    """A GstValueArray field as a list. PyGObject cannot convert
    GstValueArray through get_value() here (gst-python's overrides are not
    installed), so read it as a GValueArray, whose accessor is deprecated."""
    ok, values = structure.get_array(name)
    if not ok:
        return []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return [values.get_nth(i) for i in range(values.n_values)]


def main(argv):
    Gst.init(None)
    args = argv[1:]
    audio = bool(args) and args[0] == "--audio"
    if audio:
        args = args[1:]
    if not args:
        print(f"usage: {argv[0]} [--audio] TEXT...", file=sys.stderr)
        return 2
    sink = "audioresample ! autoaudiosink" if audio else "fakesink sync=true"
    pipeline = Gst.parse_launch(
        f"festivalsrc name=voice is-live=true voice=kal_diphone ! audioconvert ! {sink}")
    loop = GLib.MainLoop()
    words = []  # (running time, word), in order
    state = {"last_id": 0, "last_ended": False, "status": 0}

    def running_time_now():
        clock = pipeline.get_clock()
        if clock is None:
            return 0
        return max(0, clock.get_time() - pipeline.get_base_time())

    def on_message(bus, msg):
        if msg.type == Gst.MessageType.ERROR:
            err, _ = msg.parse_error()
            print(f"error: {err.message}", file=sys.stderr)
            state["status"] = 1
            loop.quit()
        elif msg.type == Gst.MessageType.ELEMENT:
            s = msg.get_structure()
            if s.has_name("miketalk/utterance"):
                # Live: stream-start is the running time of the first sample.
                start = s.get_uint64("stream-start")[1]
                texts = array_field(s, "word-texts")
                starts = array_field(s, "word-starts")
                for text, word_start in zip(texts, starts):
                    words.append((start + word_start, text))
            elif s.has_name("miketalk/speak-end"):
                if s.get_uint64("id")[1] == state["last_id"]:
                    state["last_ended"] = True
        return True

    def print_due_words():
        now = running_time_now()
        while words and words[0][0] <= now:
            at, text = words.pop(0)
            print(f"{at / Gst.SECOND:.3f} {text}", flush=True)
        if state["last_ended"] and not words:
            loop.quit()
            return False
        return True

    bus = pipeline.get_bus()
    bus.add_signal_watch()
    bus.connect("message", on_message)
    if pipeline.set_state(Gst.State.PLAYING) == Gst.StateChangeReturn.FAILURE:
        print("error: the pipeline would not play", file=sys.stderr)
        return 1
    voice = pipeline.get_by_name("voice")
    for text in args:
        text_id = voice.emit("speak", text)
        if text_id:
            state["last_id"] = text_id
    if state["last_id"] == 0:
        state["last_ended"] = True
    GLib.timeout_add(10, print_due_words)
    loop.run()
    bus.remove_signal_watch()
    pipeline.set_state(Gst.State.NULL)
    return state["status"]


if __name__ == "__main__":
    sys.exit(main(sys.argv))
