#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Forced-alignment accuracy and speed where the truth is known: festivalsrc
# speaks each sentence (its phone times are exact), speechalign aligns the
# audio to the sentence's text with PocketSphinx, and the boundaries are
# compared. Word boundaries: every word's start and end. Phone boundaries:
# every phone start inside words whose phone count agrees between Festival's
# lexicon and the CMU dictionary (the others are counted, not compared).
# Speed: audio seconds / wall seconds of the speechalign pipeline (model
# loading included), per voice.
#
# Usage (in `meson devenv` or with GST_PLUGIN_PATH=BUILD/gst):
#   align_bench.py [--voices kal_diphone,cmu_us_slt_arctic_hts] [--sentences N]
#                  [--aligners sphinx,dtw,auto] [--reference-voice V | --cross]
# Each aligner runs on the same recordings, one after the other per
# sentence, so their speeds share the machine's load. --cross renders the
# DTW reference with the other voice (kal audio against the slt rendering
# and the reverse); --reference-voice names one voice for all (`same`: the
# recording's own voice, the flattering case). --noise-db S adds white noise
# S dB below the recording's RMS (fixed seed), the truth unchanged.
import argparse
import array
import math
import random
import statistics
import sys
import time
import warnings

import gi

gi.require_version("Gst", "1.0")
from gi.repository import GLib, Gst  # noqa: E402

warnings.filterwarnings("ignore", category=DeprecationWarning)

# Harvard sentences (IEEE Recommended Practice for Speech Quality Measurements, 1969), lists 1-5.
SENTENCES = """The birch canoe slid on the smooth planks.
Glue the sheet to the dark blue background.
It is easy to tell the depth of a well.
These days a chicken leg is a rare dish.
Rice is often served in round bowls.
The juice of lemons makes fine punch.
The box was thrown beside the parked truck.
The hogs were fed chopped corn and garbage.
Four hours of steady work faced us.
A large size in stockings is hard to sell.
The boy was there when the sun rose.
A rod is used to catch pink salmon.
The source of the huge river is the clear spring.
Kick the ball straight and follow through.
Help the woman get back to her feet.
A pot of tea helps to pass the evening.
Smoky fires lack flame and heat.
The soft cushion broke the man's fall.
The salt breeze came across from the sea.
The girl at the booth sold fifty bonds.
The small pup gnawed a hole in the sock.
The fish twisted and turned on the bent hook.
Press the pants and sew a button on the vest.
The swan dive was far short of perfect.
The beauty of the view stunned the young boy.
Two blue fish swam in the tank.
Her purse was full of useless trash.
The colt reared and threw the tall rider.
It snowed, rained, and hailed the same morning.
Read verse out loud for pleasure.
Hoist the load to your left shoulder.
Take the winding path to reach the lake.
Note closely the size of the gas tank.
Wipe the grease off his dirty face.
Mend the coat before you go out.
The wrist was badly strained and hung limp.
The stray cat gave birth to kittens.
The young girl gave no clear response.
The meal was cooked before the bell rang.
What joy there is in living.
A king ruled the state in the early days.
The ship was torn apart on the sharp reef.
Sickness kept him home the third week.
The wide road shimmered in the hot sun.
The lazy cow lay in the cool grass.
Lift the square stone over the fence.
The rope will bind the seven books at once.
Hop over the fence and plunge in.
The friendly gang left the drug store.
Mesh wire keeps chicks inside.""".split("\n")


def arrays(s, name):
    ok, v = s.get_array(name)
    return [v.get_nth(i) for i in range(v.n_values)]


def run_pipeline(pipeline, feed=None):
    bus = pipeline.get_bus()
    out = {"timelines": [], "warnings": [], "audio": bytearray(), "caps": None}
    sink = pipeline.get_by_name("out")
    if sink is not None:
        def on_sample(s):
            smp = s.emit("pull-sample")
            if out["caps"] is None:
                out["caps"] = smp.get_caps().to_string()
            b = smp.get_buffer()
            out["audio"].extend(b.extract_dup(0, b.get_size()))
            return Gst.FlowReturn.OK
        sink.set_property("emit-signals", True)
        sink.connect("new-sample", on_sample)
    pipeline.set_state(Gst.State.PLAYING)
    if feed is not None:
        feed(pipeline)
    while True:
        msg = bus.timed_pop_filtered(Gst.CLOCK_TIME_NONE, Gst.MessageType.ANY)
        if msg.type == Gst.MessageType.ELEMENT and msg.get_structure().get_name() == "miketalk/utterance":
            out["timelines"].append(msg.get_structure().copy())
        elif msg.type == Gst.MessageType.WARNING:
            out["warnings"].append(msg.parse_warning()[0].message)
        elif msg.type == Gst.MessageType.ERROR:
            raise SystemExit(msg.parse_error()[0].message)
        elif msg.type == Gst.MessageType.EOS:
            break
    pipeline.set_state(Gst.State.NULL)
    return out


def words_with_phones(s):
    """[(word, [(phone, start, end), ...])] of one timeline (pauses dropped)."""
    phones = list(zip(arrays(s, "phone-names"), arrays(s, "phone-starts"), arrays(s, "phone-ends")))
    out = []
    for w, b, e in zip(arrays(s, "word-texts"), arrays(s, "word-starts"), arrays(s, "word-ends")):
        out.append((w, b, e, [p for p in phones if p[1] >= b and p[2] <= e and p[0] != "pau" and p[2] > p[1]]))
    return out


def pct(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--voices", default="kal_diphone,cmu_us_slt_arctic_hts")
    ap.add_argument("--sentences", type=int, default=len(SENTENCES))
    ap.add_argument("--aligners", default="sphinx")
    ap.add_argument("--reference-voice", default="")
    ap.add_argument("--cross", action="store_true",
                    help="the DTW reference in the other voice of --voices")
    ap.add_argument("--noise-db", type=float, default=None)
    ap.add_argument("--write-raw", metavar="DIR",
                    help="only write each sentence's festivalsrc audio as DIR/<voice>-<n>.raw and a list "
                    "DIR/list.tsv (raw, rate, text) for miketalk-near-miss")
    ap.add_argument("--wrong", action="store_true",
                    help="also align each recording to the next sentence's text (the confidence's spread)")
    args = ap.parse_args()
    Gst.init(None)
    voices = args.voices.split(",")
    aligners = args.aligners.split(",")
    for voice in voices:
        reference = voice if args.reference_voice == "same" else args.reference_voice
        if args.cross:
            others = [v for v in voices if v != voice]
            reference = others[0] if others else voice
        stats = {a: {"word": [], "phone": [], "compared": 0, "skipped": 0, "wall": 0.0, "failures": 0,
                     "conf": [], "wrong_conf": [], "wrong_refused": 0} for a in aligners}
        audio_s = 0.0
        for text in SENTENCES[: args.sentences]:
            src = run_pipeline(Gst.parse_launch(
                'festivalsrc voice=%s text="%s" ! appsink name=out sync=false' % (voice, text)))
            truth = src["timelines"]
            if len(truth) != 1:
                print("skipped (%d utterances): %s" % (len(truth), text))
                continue
            ok, rate = truth[0].get_int("sample-rate")
            data = bytes(src["audio"])
            if args.write_raw:
                raw = "%s/%s-%02d.raw" % (args.write_raw, voice, SENTENCES.index(text))
                with open(raw, "wb") as f:
                    f.write(data)
                with open(args.write_raw + "/list.tsv", "a") as f:
                    f.write("%s\t%d\t%s\n" % (raw, rate, text))
                continue
            audio_s += len(data) / 2 / rate
            if args.noise_db is not None:
                x = array.array("h", data)
                rms = math.sqrt(sum(v * v for v in x) / len(x))
                rng = random.Random(len(x))
                sd = rms * 10 ** (-args.noise_db / 20)
                data = array.array("h", (max(-32768, min(32767, int(round(v + rng.gauss(0, sd))))) for v in x)).tobytes()

            def feed(pl):
                b = Gst.Buffer.new_wrapped(data)
                b.pts = 0
                b.duration = Gst.util_uint64_scale_int(len(data) // 2, Gst.SECOND, rate)
                pl.get_by_name("in").emit("push-buffer", b)
                pl.get_by_name("in").emit("end-of-stream")

            def aligned(aligner, transcript):
                p = Gst.parse_launch(
                    "appsrc name=in format=time caps=audio/x-raw,format=S16LE,channels=1,rate=%d,layout=interleaved ! "
                    "speechalign name=a ! fakesink sync=false" % rate)
                a = p.get_by_name("a")
                a.set_property("transcript", transcript)
                a.set_property("min-confidence", 0.0)  # every score is recorded
                a.set_property("aligner", aligner)
                a.set_property("reference-voice", reference)
                return run_pipeline(p, feed)

            for aligner in aligners:
                st = stats[aligner]
                t0 = time.monotonic()
                got = aligned(aligner, text)
                st["wall"] += time.monotonic() - t0
                if got["warnings"] or len(got["timelines"]) != 1:
                    st["failures"] += 1
                    print("%s not aligned: %s %s" % (aligner, text, got["warnings"]))
                    continue
                st["conf"].append(got["timelines"][0].get_double("confidence")[1])
                if args.wrong:
                    # The same audio with the next sentence's text: refused (no
                    # path) or its confidence, which min-confidence must reject.
                    other = SENTENCES[(SENTENCES.index(text) + 1) % len(SENTENCES)]
                    bad = aligned(aligner, other)
                    if bad["warnings"]:
                        st["wrong_refused"] += 1
                    else:
                        st["wrong_conf"].append(bad["timelines"][0].get_double("confidence")[1])
                tw, gw = words_with_phones(truth[0]), words_with_phones(got["timelines"][0])
                if [w[0].lower() for w in tw] != [w[0] for w in gw]:
                    print("word lists differ: %s / %s" % ([w[0] for w in tw], [w[0] for w in gw]))
                    continue
                for a, b in zip(tw, gw):
                    st["word"] += [abs(a[1] - b[1]) / 1e6, abs(a[2] - b[2]) / 1e6]
                    if len(a[3]) == len(b[3]):
                        st["compared"] += 1
                        st["phone"] += ([abs(x[1] - y[1]) / 1e6 for x, y in zip(a[3], b[3])] +
                                        [abs(a[3][-1][2] - b[3][-1][2]) / 1e6])
                    else:
                        st["skipped"] += 1
        for aligner in aligners:
            st = stats[aligner]
            name = aligner + ("" if aligner == "sphinx" else " (reference %s)" % (reference or "default"))
            if not st["word"]:
                print("%s, %s: nothing aligned" % (voice, name))
                continue
            if args.write_raw:
                continue
            print("%s, %s: %d sentences, %d not aligned; word boundaries %d: median %.1f ms, p90 %.1f ms; "
                  "phone boundaries %d (in %d words, %d words with other phone counts skipped): median %.1f ms, "
                  "p90 %.1f ms; speed %.1fx real time (%.1f s audio in %.1f s, pipeline and model loads included)"
                  % (voice, name, args.sentences, st["failures"], len(st["word"]), statistics.median(st["word"]),
                     pct(st["word"], 0.9), len(st["phone"]), st["compared"], st["skipped"],
                     statistics.median(st["phone"]), pct(st["phone"], 0.9), audio_s / st["wall"], audio_s,
                     st["wall"]), flush=True)
            c = st["conf"]
            print("%s, %s: confidence of the right transcript: min %.3f, p10 %.3f, median %.3f"
                  % (voice, name, min(c), pct(c, 0.1), statistics.median(c)), flush=True)
            if args.wrong:
                w = st["wrong_conf"]
                print("%s, %s: another sentence's transcript: %d refused (no path), %d aligned%s"
                      % (voice, name, st["wrong_refused"], len(w),
                         (": confidence median %.3f, p90 %.3f, max %.3f"
                          % (statistics.median(w), pct(w, 0.9), max(w))) if w else ""), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
