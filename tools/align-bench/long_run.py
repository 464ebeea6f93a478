#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Long-recording transcript alignment (docs/speechalign.md, "Long
# recordings"): builds a WAV of pocketsphinx-testdata's recordings
# (goforward.raw and the five LibriVox clips, in turn, repeated) of at least
# --minutes, with their transcriptions as one transcript, runs
#   filesrc ! wavparse ! speechalign transcript-location=... ! fakesink
# and reports: the utterances, whether every word came out in order, the
# wall time at which the first utterance left, the total wall time, and the
# peak resident memory of this process (the pipeline) and its children (the
# Festival helper: the DTW reference, words the dictionary lacks). --aligner
# and --reference-voice choose speechalign's aligner.
#
# Run with GST_PLUGIN_PATH=build/gst MIKETALK_FESTIVAL_HELPER=build/lib/tts/miketalk-festival-helper
import argparse
import warnings as pywarnings
import os
import resource
import sys
import tempfile
import time
import wave

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

pywarnings.simplefilter("ignore", DeprecationWarning)  # GValueArray.get_nth: the only accessor here
DATA = "/usr/share/pocketsphinx/test/data/"


def recordings():
    """[(samples bytes at 16 kHz, [words])] of the testdata recordings."""
    out = []
    with open(DATA + "goforward.raw", "rb") as f:
        out.append((f.read(), ["go", "forward", "ten", "meters"]))
    with open(DATA + "librivox/transcription") as f:
        for line in f:
            open_at = line.rfind("(")
            file_id = line[open_at + 1:line.rfind(")")]
            words = [w for w in line[:open_at].split() if w not in ("<s>", "</s>")]
            with wave.open(DATA + "librivox/" + file_id + ".wav") as w:
                assert w.getframerate() == 16000 and w.getnchannels() == 1 and w.getsampwidth() == 2
                out.append((w.readframes(w.getnframes()), words))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=60)
    ap.add_argument("--aligner", default="sphinx", help="speechalign's aligner: sphinx, dtw or auto")
    ap.add_argument("--reference-voice", default="", help="the DTW reference's Festival voice (empty: default)")
    args = ap.parse_args()
    Gst.init(None)
    recs = recordings()
    tmp = tempfile.mkdtemp(prefix="speechalign-long-")
    wav_path, text_path = os.path.join(tmp, "long.wav"), os.path.join(tmp, "long.txt")
    words, samples = [], 0
    with wave.open(wav_path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(16000)
        k = 0
        while samples < args.minutes * 60 * 16000:
            data, ws = recs[k % len(recs)]
            w.writeframes(data)
            samples += len(data) // 2
            words += ws
            k += 1
    with open(text_path, "w") as f:
        # One line per recording would do as well; the aligner reads words.
        f.write(" ".join(words) + "\n")
    audio_s = samples / 16000
    print("%.1f s of audio (%d recordings), %d words" % (audio_s, k, len(words)), flush=True)

    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    p = Gst.parse_launch("filesrc location=%s ! wavparse ! speechalign name=a transcript-location=%s ! "
                         "fakesink sync=false" % (wav_path, text_path))
    p.get_by_name("a").set_property("aligner", args.aligner)
    p.get_by_name("a").set_property("reference-voice", args.reference_voice)
    bus = p.get_bus()
    t0 = time.monotonic()
    p.set_state(Gst.State.PLAYING)
    first = None
    utterances, got, warnings = 0, [], []
    low = []
    while True:
        msg = bus.timed_pop_filtered(Gst.CLOCK_TIME_NONE, Gst.MessageType.ANY)
        if msg.type == Gst.MessageType.ELEMENT and msg.get_structure().get_name() == "miketalk/utterance":
            s = msg.get_structure()
            if first is None:
                first = time.monotonic() - t0
            utterances += 1
            ok, texts = s.get_array("word-texts")
            got += [texts.get_nth(i) for i in range(texts.n_values)] if texts is not None else []
            ok, c = s.get_double("confidence")
            if ok:
                low.append(c)
        elif msg.type == Gst.MessageType.WARNING:
            warnings.append(msg.parse_warning()[0].message)
        elif msg.type == Gst.MessageType.ERROR:
            raise SystemExit(msg.parse_error()[0].message)
        elif msg.type == Gst.MessageType.EOS:
            break
    wall = time.monotonic() - t0
    # Festival's helper process (the DTW reference's renderer) still runs:
    # its peak RSS from /proc, as RUSAGE_CHILDREN counts only ended children.
    helpers = []
    for task in os.listdir("/proc/self/task"):
        with open("/proc/self/task/%s/children" % task) as f:
            helpers += f.read().split()
    for pid in helpers:
        with open("/proc/%s/status" % pid) as f:
            hwm = [l.split()[1] for l in f if l.startswith("VmHWM:")]
        with open("/proc/%s/comm" % pid) as f:
            print("child %s (%s): peak RSS %.1f MB" % (pid, f.read().strip(), int(hwm[0]) / 1024 if hwm else -1))
    p.set_state(Gst.State.NULL)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rss_children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    print("%d utterances, %d warnings%s" % (utterances, len(warnings), (": " + warnings[0]) if warnings else ""))
    print("words: %d of %d out, in order: %s" % (len(got), len(words), got == words))
    if low:
        print("confidence: min %.3f, median %.3f" % (min(low), sorted(low)[len(low) // 2]))
    print("first utterance left after %.2f s of wall time; all done in %.1f s (%.1fx real time)"
          % (first if first is not None else -1, wall, audio_s / wall))
    print("peak RSS: %.1f MB (%.1f MB before the pipeline started); children %.1f MB"
          % (rss / 1024, rss_before / 1024, rss_children / 1024), flush=True)
    os.remove(wav_path)
    os.remove(text_path)
    os.rmdir(tmp)
    return 0 if got == words and not warnings else 1


if __name__ == "__main__":
    sys.exit(main())
