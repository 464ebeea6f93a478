#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# speechalign in label mode, end to end: festivalsrc speaks a sentence into a
# WAV file and reports its exact phone timeline; that timeline is written as a
# Praat TextGrid; speechalign reads the WAV and the TextGrid and must send the
# very same timeline (phones, words, sample-exact times) and the very same
# audio samples; then check_pipeline runs the README-style pipeline
# speechalign ! vismorph ! x264enc ! mp4mux and checks the decoded video (frame
# count, PTS, A/V start and end, mouth-vs-voice lag within one frame).
#
# Usage: speechalign_labels.py CHECK_PIPELINE WORKDIR
import os
import subprocess
import sys

import warnings

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

warnings.filterwarnings("ignore", category=DeprecationWarning)

from pipeline_checks import arrays, check, failed  # noqa: E402

TEXT = "Bob bought a big map, and Peter picked a peck of pickled peppers."


def run(launch):
    """Runs a pipeline to EOS; returns (miketalk/utterance structures, warnings, samples)."""
    pipeline = Gst.parse_launch(launch)
    sink = pipeline.get_by_name("out")
    data = bytearray()
    if sink is not None:
        sink.set_property("emit-signals", True)

        def on_sample(s):
            buf = s.emit("pull-sample").get_buffer()
            data.extend(buf.extract_dup(0, buf.get_size()))
            return Gst.FlowReturn.OK

        sink.connect("new-sample", on_sample)
    bus = pipeline.get_bus()
    pipeline.set_state(Gst.State.PLAYING)
    timelines, warnings = [], []
    while True:
        msg = bus.timed_pop_filtered(Gst.CLOCK_TIME_NONE, Gst.MessageType.ANY)
        if msg.type == Gst.MessageType.ELEMENT and msg.get_structure().get_name() == "miketalk/utterance":
            timelines.append(msg.get_structure().copy())
        elif msg.type == Gst.MessageType.WARNING:
            warnings.append(msg.parse_warning()[0].message)
        elif msg.type == Gst.MessageType.ERROR:
            pipeline.set_state(Gst.State.NULL)
            raise SystemExit("pipeline error: " + msg.parse_error()[0].message)
        elif msg.type == Gst.MessageType.EOS:
            break
    pipeline.set_state(Gst.State.NULL)
    return timelines, warnings, bytes(data)


def flatten(timelines):
    """The phones and words of consecutive timelines on one absolute ns axis, pauses merged."""
    phones, words = [], []
    for s in timelines:
        ok, start = s.get_uint64("stream-start")
        for n, b, e in zip(arrays(s, "phone-names"), arrays(s, "phone-starts"), arrays(s, "phone-ends")):
            if phones and phones[-1][0] == "pau" and n == "pau":
                phones[-1][2] = start + e
            else:
                phones.append([n, start + b, start + e])
        for n, b, e in zip(arrays(s, "word-texts"), arrays(s, "word-starts"), arrays(s, "word-ends")):
            words.append((n, start + b, start + e))
    return [tuple(p) for p in phones], words


def seconds(ns):
    return "%d.%09d" % (ns // 1000000000, ns % 1000000000)


def textgrid(phones, words, end):
    """A long-format TextGrid, as Praat writes it (9 decimals: sample-exact)."""
    out = ['File type = "ooTextFile"', 'Object class = "TextGrid"', "", "xmin = 0", "xmax = " + seconds(end),
           "tiers? <exists>", "size = 2", "item []:"]
    tiers = [("words", [(w[0], w[1], w[2]) for w in words]), ("phones", phones)]
    for k, (name, items) in enumerate(tiers, 1):
        # Fill the word tier's gaps with empty intervals, as Praat requires.
        filled, at = [], 0
        for text, b, e in items:
            if b > at:
                filled.append(("", at, b))
            filled.append((text, b, e))
            at = e
        if at < end:
            filled.append(("", at, end))
        out += ["    item [%d]:" % k, '        class = "IntervalTier"', '        name = "%s"' % name,
                "        xmin = 0", "        xmax = " + seconds(end), "        intervals: size = %d" % len(filled)]
        for j, (text, b, e) in enumerate(filled, 1):
            out += ["        intervals [%d]:" % j, "            xmin = " + seconds(b),
                    "            xmax = " + seconds(e), '            text = "%s"' % text.replace('"', '""')]
    return "\n".join(out) + "\n"


def main():
    check_pipeline, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    Gst.init(None)
    wav = os.path.join(workdir, "speechalign-voice.wav")
    grid = os.path.join(workdir, "speechalign-voice.TextGrid")
    src_timelines, _, src_audio = run(
        'festivalsrc voice=kal_diphone text="%s" ! tee name=t ! queue ! wavenc ! filesink location=%s '
        "t. ! queue ! appsink name=out sync=false" % (TEXT, wav))
    check(len(src_timelines) >= 1, "festivalsrc reported %d utterance(s)" % len(src_timelines))
    phones, words = flatten(src_timelines)
    ok, rate = src_timelines[0].get_int("sample-rate")
    end = (len(src_audio) // 2) * 1000000000 // rate
    with open(grid, "w", encoding="utf-8") as f:
        f.write(textgrid(phones, words, end))

    got_timelines, warnings, got_audio = run(
        "filesrc location=%s ! wavparse ! speechalign labels-location=%s ! appsink name=out sync=false" % (wav, grid))
    check(warnings == [], "speechalign warned nothing (%s)" % warnings)
    check(got_audio == src_audio, "speechalign passed the %d samples through unchanged (got %d)"
          % (len(src_audio) // 2, len(got_audio) // 2))
    got_phones, got_words = flatten(got_timelines)
    check(got_phones == phones, "speechalign's phones are festivalsrc's, sample-exact (%d phones)" % len(phones))
    if got_phones != phones:
        for a, b in zip(phones, got_phones):
            if a != b:
                print("  first difference: festivalsrc %s, speechalign %s" % (a, b))
                break
    check(got_words == words, "speechalign's words are festivalsrc's (%d words)" % len(words))
    for s in got_timelines:
        ok, r = s.get_int("sample-rate")
        check(r == rate and s.get_string("phone-set") == "radio", "utterance at the audio's rate in radio phones")

    out = os.path.join(workdir, "speechalign-labels.mp4")
    launch = ("filesrc location=%s ! wavparse ! audioconvert ! audioresample ! speechalign labels-location=%s ! "
              "vismorph name=v ! x264enc ! mp4mux name=m ! filesink location=@OUT@ "
              "v.audio ! audioconvert ! audioresample ! audio/x-raw,rate=48000 ! avenc_aac ! m." % (wav, grid))
    # Festival's voice through speechalign: the Festival pipelines' floor (check_pipeline.cc; r 0.71 here).
    r = subprocess.run([check_pipeline, "--launch", launch, "--out", out, "--workdir", workdir, "--audio",
                        "--min-correlation", "0.4"])
    check(r.returncode == 0, "check_pipeline on speechalign ! vismorph ! mp4")
    print("%d failure(s)" % failed())
    return 1 if failed() else 0


if __name__ == "__main__":
    sys.exit(main())
