#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# The aligners on real speech no one here wrote: pocketsphinx-testdata's
# goforward.raw and its five LibriVox clips with their transcriptions.
# There is no exact truth here, so this prints, per recording and aligner,
# whether it aligned (and any warning), its confidence, the words in order,
# the wall time, and how far each word boundary lies from PocketSphinx's
# (the two aligners' disagreement, not an error against truth).
#
# Usage (GST_PLUGIN_PATH=BUILD/gst MIKETALK_FESTIVAL_HELPER=...):
#   real_speech.py [--aligners sphinx,dtw] [--reference-voice V]
import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from align_bench import Gst, arrays, pct, run_pipeline  # noqa: E402

DATA = "/usr/share/pocketsphinx/test/data/"


def recordings():
    out = [("goforward", "filesrc location=%sgoforward.raw ! rawaudioparse format=pcm pcm-format=s16le "
            "sample-rate=16000 num-channels=1" % DATA, "go forward ten meters", 2.786)]
    with open(DATA + "librivox/transcription") as f:
        for line in f:
            open_at = line.rfind("(")
            file_id = line[open_at + 1:line.rfind(")")]
            words = [w for w in line[:open_at].split() if w not in ("<s>", "</s>")]
            path = "%slibrivox/%s.wav" % (DATA, file_id)
            out.append((file_id[-4:], "filesrc location=%s ! wavparse" % path, " ".join(words),
                        (os.path.getsize(path) - 44) / 2 / 16000))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--aligners", default="sphinx,dtw")
    ap.add_argument("--reference-voice", default="")
    args = ap.parse_args()
    Gst.init(None)
    aligners = args.aligners.split(",")
    wall = {a: 0.0 for a in aligners}
    diffs = {a: [] for a in aligners}
    audio = 0.0
    for name, source, transcript, seconds in recordings():
        audio += seconds
        words = {}
        for aligner in aligners:
            p = Gst.parse_launch("%s ! audioconvert ! audioresample ! speechalign name=a ! fakesink sync=false"
                                 % source)
            a = p.get_by_name("a")
            a.set_property("transcript", transcript)
            a.set_property("aligner", aligner)
            a.set_property("reference-voice", args.reference_voice)
            t0 = time.monotonic()
            got = run_pipeline(p)
            wall[aligner] += time.monotonic() - t0
            tl = got["timelines"]
            texts = [w for s in tl for w in arrays(s, "word-texts")]
            bounds = [(b, e) for s in tl for b, e in zip(arrays(s, "word-starts"), arrays(s, "word-ends"))]
            conf = [s.get_double("confidence")[1] for s in tl]
            in_order = texts == transcript.split()
            words[aligner] = bounds
            print("%s %s: %s, confidence %s, words in order: %s%s" % (
                name, aligner, "aligned" if not got["warnings"] else "NOT aligned",
                ",".join("%.3f" % c for c in conf), in_order,
                "" if not got["warnings"] else " (%s)" % got["warnings"][0]), flush=True)
            if aligner != "sphinx" and "sphinx" in words and len(words["sphinx"]) == len(bounds):
                for (b0, e0), (b1, e1) in zip(words["sphinx"], bounds):
                    diffs[aligner] += [abs(b0 - b1) / 1e6, abs(e0 - e1) / 1e6]
    for aligner in aligners:
        d = diffs[aligner]
        print("%s: %.1f s of audio in %.1f s wall (%.1fx real time, pipeline and model loads included)%s" % (
            aligner, audio, wall[aligner], audio / wall[aligner],
            "; word boundaries vs PocketSphinx's: %d, median %.1f ms, p90 %.1f ms" % (
                len(d), statistics.median(d), pct(d, 0.9)) if d else ""), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
