#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# miketalk-timeline's text and recording inputs: its JSON must be exactly the
# timeline festivalsrc / speechalign report on the bus for the same input
# (phones and words in ns from the stream's start), and a missing audio file
# must fail naming the file.
import json
import subprocess
import sys

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

from pipeline_checks import arrays, check, failed  # noqa: E402

CLIP = "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0880.wav"
CLIP_TEXT = "he was not an ill disposed young man"


def bus_timeline(launch, element, props):
    """(phones, words) of every miketalk/utterance message, at stream time."""
    p = Gst.parse_launch(launch)
    for k, v in props.items():
        p.get_by_name(element).set_property(k, v)
    bus = p.get_bus()
    p.set_state(Gst.State.PLAYING)
    phones, words = [], []
    while True:
        m = bus.timed_pop_filtered(Gst.CLOCK_TIME_NONE, Gst.MessageType.ANY)
        if m.type == Gst.MessageType.ELEMENT and m.get_structure().get_name() == "miketalk/utterance":
            s = m.get_structure()
            ok, at = s.get_uint64("stream-start")
            for n, b, e in zip(arrays(s, "phone-names"), arrays(s, "phone-starts"), arrays(s, "phone-ends")):
                if phones and phones[-1][0] == "pau" and n == "pau" and phones[-1][2] == at + b:
                    phones[-1] = ("pau", phones[-1][1], at + e)
                else:
                    phones.append((n, at + b, at + e))
            for w, b, e in zip(arrays(s, "word-texts"), arrays(s, "word-starts"), arrays(s, "word-ends")):
                words.append((w, at + b, at + e))
        elif m.type in (Gst.MessageType.EOS, Gst.MessageType.ERROR):
            break
    p.set_state(Gst.State.NULL)
    return phones, words


def tool_timeline(tool, args):
    r = subprocess.run([tool] + args + ["--to", "json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(r.returncode == 0, "miketalk-timeline %s exits with 0 (%s)" % (args[0], r.stderr.strip()))
    j = json.loads(r.stdout) if r.returncode == 0 else {"phones": [], "words": []}
    return ([(p["phone"], p["start-ns"], p["end-ns"]) for p in j["phones"]],
            [(w["text"], w["start-ns"], w["end-ns"]) for w in j["words"]])


def main():
    import warnings
    warnings.simplefilter("ignore", DeprecationWarning)  # GValueArray.get_nth
    tool = sys.argv[1]
    Gst.init(None)

    text = "Hello world. The timeline of two sentences."
    want = bus_timeline("festivalsrc name=src ! fakesink sync=false", "src", {"text": text, "voice": "kal_diphone"})
    got = tool_timeline(tool, ["--text", text, "--voice", "kal_diphone"])
    check(len(want[1]) == 7, "festivalsrc said the 7 words (%d)" % len(want[1]))
    check(got == want, "--text gives festivalsrc's phones and words, ns-exact (%d phones)" % len(want[0]))

    want = bus_timeline("filesrc location=%s ! wavparse ! audioconvert ! audioresample ! speechalign name=a ! "
                        "fakesink sync=false" % CLIP, "a", {"transcript": CLIP_TEXT})
    got = tool_timeline(tool, ["--audio", CLIP, "--transcript-text", CLIP_TEXT])
    check([w[0] for w in got[1]] == CLIP_TEXT.split(), "--audio gives the transcript's words in order")
    check(got == want, "--audio gives speechalign's phones and words, ns-exact (%d phones)" % len(want[0]))

    r = subprocess.run([tool, "--audio", "/nonexistent/voice.wav", "--transcript-text", "hello", "--to", "srt"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(r.returncode == 1 and r.stderr == "miketalk-timeline: /nonexistent/voice.wav: the audio file cannot be "
          "opened\n", "a missing audio file is named (%r)" % r.stderr)
    r = subprocess.run([tool, "--audio", CLIP, "--to", "srt"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(r.returncode == 2 and r.stderr.startswith("usage: "), "--audio without a transcript prints the usage")
    print("%d failure(s)" % failed())
    return 1 if failed() else 0


if __name__ == "__main__":
    sys.exit(main())
