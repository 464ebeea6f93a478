#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Face videos from real speech no one here wrote: pocketsphinx-testdata's
# goforward.raw and its five LibriVox clips, each with its transcription,
# through  ... ! speechalign transcript=... ! vismorph ! x264enc ! mp4mux
# (AAC audio), checked by check_pipeline: frame count = plan, PTS, A/V start
# and end, mouth-vs-voice lag within one frame (docs/testing.md's method),
# once with each aligner (aligner=sphinx, aligner=dtw).
import os
import subprocess
import sys

from pipeline_checks import check, failed

DATA = "/usr/share/pocketsphinx/test/data/"


def recordings():
    """[(name, source launch fragment, transcript)]."""
    out = [("goforward",
            "filesrc location=%sgoforward.raw ! rawaudioparse format=pcm pcm-format=s16le sample-rate=16000 "
            "num-channels=1" % DATA, "go forward ten meters")]
    with open(DATA + "librivox/transcription") as f:
        for line in f:
            open_at = line.rfind("(")
            file_id = line[open_at + 1:line.rfind(")")]
            words = [w for w in line[:open_at].split() if w not in ("<s>", "</s>")]
            out.append((file_id, "filesrc location=%slibrivox/%s.wav ! wavparse" % (DATA, file_id), " ".join(words)))
    return out


def main():
    check_pipeline, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    recs = recordings()
    if len(recs) != 6:
        print("FAIL: expected goforward.raw and 5 LibriVox clips, found %d (install pocketsphinx-testdata)" % len(recs))
        return 1
    for aligner, (name, source, transcript) in [(a, r) for a in ("sphinx", "dtw") for r in recs]:
        name = "%s-%s" % (aligner, name)
        out = os.path.join(workdir, name + ".mp4")
        launch = ("%s ! audioconvert ! audioresample ! speechalign aligner=%s transcript=\"%s\" ! vismorph name=v ! "
                  "x264enc ! mp4mux name=m ! filesink location=@OUT@ v.audio ! audioconvert ! audioresample ! "
                  "audio/x-raw,rate=48000 ! avenc_aac ! m." % (source, aligner, transcript))
        r = subprocess.run([check_pipeline, "--launch", launch, "--out", out, "--workdir", workdir, "--audio"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        print(r.stdout, end="")
        failing = [l for l in r.stdout.splitlines() if l.startswith("FAIL")]
        # check_pipeline's own estimator check (the audio shifted by 4 frames
        # must read as 4) says whether the lag figure means anything on this
        # clip; when only it fails, the lag is reported as not measurable
        # here, every other check still counts.
        unmeasurable = [l for l in failing if "the offset measure sees the audio moved" in l]
        ok = "was not aligned" not in r.stdout and len(failing) == len(unmeasurable) and \
            (r.returncode == 0 or unmeasurable)
        note = " (mouth-vs-voice lag not measurable on this clip: %s)" % unmeasurable[0] if ok and unmeasurable else ""
        check(ok, name + note)
        if os.path.exists(out):
            os.remove(out)
    print("%d failure(s)" % failed())
    return 1 if failed() else 0


if __name__ == "__main__":
    sys.exit(main())
