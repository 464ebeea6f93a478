#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# miketalk-model from-video on a synthetic recording with known truth
# (docs/recording.md): Festival reads a short script, the synthetic subject
# says it with coarticulated mouth shapes, head motion, brightness drift,
# noise and x264 crf 23 (tools/recording-truth/make_recording.py); the model
# built from it is measured against the truth (exemplar PSNR, registration
# error, flow EPE beside clean stills); then every kind of bad input must give
# its exact message.
#
# Usage: from_video.py test|bad|bench TOOLS_BUILD_DIR SOURCE_DIR WORKDIR
#   test:  288x360, the model and the floors below (about 2.5 minutes on the shared 2-core machine)
#   bad:   288x360, every bad input (about 1.5 minutes)
#   bench: 384x480 and a 4K copy (--check-only, peak RSS); prints the figures, no floors
import glob
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time

from recording_checks import SCRIPT, X264, check, run, ffmpeg, failed


def main():
    mode, build, source, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    model_tool = os.path.join(build, "tools/model/miketalk-model")
    truth_tool = os.path.join(build, "tools/recording-truth/miketalk-recording-truth")
    maker = os.path.join(source, "tools/recording-truth/make_recording.py")
    size, height = ("384x480", "480") if mode == "bench" else ("288x360", "360")
    rec = os.path.join(work, "rec.mp4")
    t0 = time.time()
    r = run(["/usr/bin/python3", maker, truth_tool, SCRIPT, rec, "--size", size])
    check(r.returncode == 0, "the synthetic recording is made (%s, %.1f s) %s" % (size, time.time() - t0, r.stderr))

    out = os.path.join(work, "model")
    if mode == "bad":
        return bad_input(model_tool, work, rec, out, height)

    # ---- The model and its measures.
    t0 = time.time()
    r = run(["/usr/bin/time", "-f", "peak-rss-kb %M", "nice", "-n", "10", model_tool, "from-video", rec,
             "--transcript", SCRIPT, "--height", height, out])
    seconds = time.time() - t0
    print(r.stdout + r.stderr)
    check(r.returncode == 0, "from-video builds the model (%.1f s)" % seconds)
    check(r.stdout.startswith(out + ": 16 visemes from 178 frames, 240 flows ("),
          "the summary line names 16 visemes, 178 frames, 240 flows")
    check(run([model_tool, "verify", out]).returncode == 0, "miketalk-model verify passes")
    check(glob.glob(out + ".work-*") == [] and glob.glob(out + ".partial-*") == [],
          "no work or partial folder is left behind")
    report = json.load(open(out + ".report.json"))
    check([v["viseme"] for v in report["visemes"]] ==
          "p f t w ch k i e aa uh @@ oo u w-au o-ou #".split(), "the report names the 16 visemes in order")
    check(all(v["candidates"] >= 1 and 0 <= v["time_s"] <= 7.2 for v in report["visemes"]),
          "each viseme has a time in the recording and at least one candidate")
    check(os.path.getsize(out + ".report.png") > 10000, "the contact sheet is written")
    # The model says the script (the living face off: no blinks, brows, glances or head motion, so the
    # still face should not change from frame to frame): evaluate measures the flicker there.
    sentence = os.path.join(work, "sentence.bgr")
    r = run(["gst-launch-1.0", "-q", "festivalsrc", "text=" + SCRIPT, "!", "vismorph", "model=" + out, "blinks=false",
             "brows=false", "gaze=false", "head-motion=0", "!", "videoconvert", "!", "video/x-raw,format=BGR", "!",
             "filesink", "location=" + sentence])
    check(r.returncode == 0 and os.path.getsize(sentence) > 0, "the model renders the script " + r.stderr[-300:])
    r = run([truth_tool, "evaluate", out + ".report.json", rec[:-4] + ".truth.tsv", out, "--size", size,
             "--pairs", "30" if mode == "test" else "60", "--timeline", rec[:-4] + ".timeline", "--flicker", sentence])
    check(r.returncode == 0, "the evaluation runs " + r.stderr)
    m = json.loads(r.stdout)
    print(json.dumps({k: v for k, v in m.items() if k != "visemes"}, indent=1))
    for v in m["visemes"]:
        print("  %-5s frame %3d  PSNR mouth vs viseme %6.2f dB  vs its true pose %6.2f dB  registration %.3f px "
              "(max %.3f)  noise-free vs viseme: its frame %5.2f dB, best frame of its phones %5.2f dB (%d)" % (
                  v["viseme"], v["frame"], v["psnr_mouth_vs_viseme"], v["psnr_mouth_vs_true_pose"],
                  v["registration_error_mean_px"], v["registration_error_max_px"], v["psnr_frame_truth_vs_viseme"],
                  v["psnr_best_own_frame_vs_viseme"], v["best_own_frame_vs_viseme"]))
    if mode == "test":
        # Floors about 1 dB / 0.1 px from the figures measured at 288x360 (docs/recording.md, "Measured");
        # those of the clean face (EPE, end images, morph, flicker, the exemplars' mouths against their truth)
        # from seeds 1-3 of this recording (docs/recording.md, "A clean face"), with a margin of about the
        # spread between the seeds below the lowest seed.
        check(m["registration_error_max_px"] < 0.5, "registration error under 0.5 px everywhere in the mouth box")
        check(m["registration_error_mean_px"] < 0.1, "mean registration error under 0.1 px (measured 0.054)")
        check(m["psnr_mouth_vs_true_pose_min"] >= 34.2,
              "every exemplar's mouth box >= 34.2 dB from the true render of its frame (seeds 1-3: min 34.89-34.98; "
              "the whole speech region of each frame's own pixels, before: 34.42-34.83)")
        check(m["psnr_mouth_vs_viseme_mean"] >= 27.7 and m["psnr_mouth_vs_viseme_min"] >= 21.0,
              "exemplar mouths against the ideal viseme renders: mean >= 27.7 dB, min >= 21 dB (measured 28.7 and "
              "22.0; the recording's own best frames reach 34.0 and 24.9, noise-free)")
        check(m["psnr_frame_truth_vs_viseme_mean"] >= 30.8,
              "the chosen frames' true mouths against the ideal visemes: mean >= 30.8 dB (measured 31.8; the medoid "
              "chose 29.9, the best frames of the visemes' phones 34.0)")
        check(m["flow_epe_model"] - m["flow_epe_clean_stills"] < 0.3,
              "flow EPE within 0.3 px of clean stills' (seeds 1-3: 0.07-0.19; before the clean face 0.45-0.63)")
        check(m["flow_epe_model"] < 0.35,
              "flow EPE under 0.35 px on valid pixels (seeds 1-3: 0.132-0.252; before the clean face 0.51-0.70)")
        check(m["psnr_image_vs_true_pose_mean"] >= 36.0,
              "the end images (whole image) >= 36.0 dB from their frames' true renders on mean (seeds 1-3: "
              "36.60-37.18; before the clean face 36.36-36.90)")
        check(m["morph_psnr_model"] >= 35.5,
              "morphs of the model against the true in-betweens: mean >= 35.5 dB (seeds 1-3: 35.98-36.39; clean "
              "stills 45.6-45.9)")
        check(m["flicker_still_speech"] < 0.1 and m["flicker_still"] < 0.05,
              "the still face in the rendered script changes by < 0.1 grey levels a frame in the speech region "
              "and < 0.05 over the whole image (seeds 1-3: 0.017-0.053 and 0.007-0.023; each image's own "
              "pixels in the speech region, before: 0.33-0.37 and 0.15-0.17)")
        check(m["psnr_image_vs_true_pose_mean"] - m["morph_psnr_model"] < 1.5,
              "the morphs within 1.5 dB of their own end images' PSNR against the truth (measured 36.9 and 36.4)")
    else:
        print("from-video at %s: %.1f s" % (size, seconds))

    if mode == "bench":
        # miketalk-bench quality on the default model, in this run, over the same spread pairs as
        # evaluate's "bench_quality_*" (the bench's measure in the model's geometry) above.
        bench_tool = os.path.join(build, "tools/bench/miketalk-bench")
        r = run([bench_tool, "quality", "--model", os.path.join(build, "data/models/default"), "--pairs", "60",
                 "--json"])
        check(r.returncode == 0, "miketalk-bench quality on the default model " + r.stderr[-300:])
        q = json.loads(r.stdout)["all"] if r.returncode == 0 else {}
        print("miketalk-bench quality, 60 pairs: default model morph %.3f dB; model from video (evaluate, the "
              "same measure in its geometry) %.3f dB (mouth box %.3f dB), its end images %.3f dB from the ideal"
              % (q.get("morph_psnr", 0), m["bench_quality_morph_psnr"], m["bench_quality_morph_psnr_mouth"],
                 m["bench_quality_end_image_psnr"]))
        # Peak RSS of a 4K copy at two lengths (the take, and the take three times over): memory must
        # not grow with the recording's length.
        for loops in (1, 3):
            big = os.path.join(work, "4k-x%d.mp4" % loops)
            ffmpeg("-stream_loop", str(loops - 1), "-i", rec, "-vf", "scale=1728:2160,pad=3840:2160:1056:0",
                   *X264, "-preset", "ultrafast", "-c:a", "aac", big)
            t0 = time.time()
            r = run([model_tool, "from-video", big, "--transcript", " ".join([SCRIPT] * loops), "--check-only",
                     big[:-4]])
            check(r.returncode == 0, "from-video --check-only on the 4K copy x%d %s" % (loops, r.stderr[-300:]))
            rep = json.load(open(big[:-4] + ".report.json")) if r.returncode == 0 else {"peak_rss_kb": 0, "frames": 0}
            print("4K input (3840x2160, --check-only, %d frames, %.1f s): peak RSS %.0f MB" % (
                rep["frames"], time.time() - t0, rep["peak_rss_kb"] / 1024))
    return 1 if failed() else 0


def bad_input(model_tool, work, rec, out, height):
    """Bad input, each with its exact message."""
    def refused(path, transcript, expected, what, extra=()):
        r = run([model_tool, "from-video", path, "--transcript", transcript, "--check-only"] + list(extra) +
                [os.path.join(work, "bad")], timeout=120)
        line = r.stderr.strip().split("\r")[-1].split("\x1b[K")[-1]
        check(r.returncode == 1 and line == "miketalk-model: " + expected, what + " (got: %s)" % line)

    nosound = os.path.join(work, "nosound.mp4")
    ffmpeg("-i", rec, "-an", "-c:v", "copy", nosound)
    refused(nosound, SCRIPT, nosound + ": the recording has no sound; record the speech with the video (the "
            "aligner needs it to find the phones)", "a video without sound")
    card = os.path.join(work, "card.mp4")
    ffmpeg("-f", "lavfi", "-i", "testsrc=size=288x360:rate=25", "-i", rec[:-4] + ".wav", "-t", "7",
           *X264, "-pix_fmt", "yuv420p", "-c:a", "aac", card)
    refused(card, SCRIPT, card + ": no face found in the recording's first second; face the camera, the whole "
            "face in the picture and lit from the front (docs/recording.md)", "a test card (no face)")
    refused(rec, "The quick brown fox jumps over the lazy dog while we chew five big shiny apples and sing how "
            "you go, bird.", rec + ": the speech does not match the transcript: the audio does not fit the "
            "transcript (the aligner found no path through all its words); give the words exactly as read",
            "speech that does not match the transcript")
    refused(rec, "Bob sees a red cat.", "transcript: the script never shows the viseme(s) 'f' (words with it: "
            "five, fever, off), 'ch' (words with it: church, judge, shoe), '@@' (words with it: bird, her, word), "
            "'oo' (words with it: thought, law, saw), 'u' (words with it: boot, book, food), 'w-au' (words with "
            "it: how, now, out), 'o-ou' (words with it: go, show, boat); add such words to the script and read "
            "them (docs/recording.md has a script that covers all 16)", "a script that misses visemes")
    short = os.path.join(work, "short.mp4")  # the picture stops after 2.5 s, the sound goes on
    ffmpeg("-i", rec, "-i", rec[:-4] + ".wav", "-map", "0:v", "-map", "1:a", "-t", "7.09", "-vf",
           "trim=duration=2.5", *X264, "-c:a", "aac", short)
    refused(short, SCRIPT, short + ": the recording shows fewer than 16 visemes: no usable frame for 'f', 't', 'ch', "
            "'uh', '@@', 'oo' (their phones fall outside the video, or the head could not be registered there); "
            "record the whole script with the face in view", "fewer than 16 visemes in the picture")
    vfr = os.path.join(work, "vfr.mp4")
    ffmpeg("-i", rec, "-vf", "select='lt(n\\,50)+not(mod(n\\,2))'", "-vsync", "vfr", *X264, "-c:a", "copy", vfr)
    refused(vfr, SCRIPT, vfr + ": the recording has a variable frame rate: frame 1 comes 40.0 ms after the "
            "last, not 61.4 ms (16.286 fps); re-encode it at a constant rate (ffmpeg -i IN -vf fps=16 -c:a copy "
            "OUT.mp4)", "a variable frame rate")
    # A work folder that cannot be written: every file is limited to 4 kB (RLIMIT_FSIZE binds root too; SIGXFSZ
    # ignored, so a write past it fails with EFBIG instead of killing the run), so the first registered frame
    # (a 288x360 PNG of a noisy face, far larger) cannot be written. The run must stop there, naming the file, and
    # remove the folder.
    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
    full = os.path.join(work, "full")
    r = run([model_tool, "from-video", rec, "--transcript", SCRIPT, "--check-only", full], preexec_fn=small_files,
            timeout=120)
    line = r.stderr.strip().split("\n")[-1].split("\r")[-1].split("\x1b[K")[-1]
    check(r.returncode == 1 and re.fullmatch(re.escape("miketalk-model: " + full) + r"\.work-\w{6}/registered-\d{6}"
                                             r"\.png: cannot write into the work folder; is the disk full, or the "
                                             r"folder not writable\?", line) is not None,
          "a work folder that cannot be written: the run stops naming the file (got: %s)" % line)
    check(glob.glob(full + "*") == [], "nothing is left of the failed run (%s)" % glob.glob(full + "*"))

    os.makedirs(out)
    r = run([model_tool, "from-video", rec, "--transcript", SCRIPT, out])
    check(r.returncode == 1 and r.stderr.strip() == "miketalk-model: " + out + ": the output already exists; "
          "remove it or name another directory", "an existing output is refused (%s)" % r.stderr.strip())

    # A long take: memory does not grow with it (docs/recording.md, "Memory"). The take, and the take three
    # times over with the transcript read three times, --check-only: the second's peak RSS within 12 MB of
    # the first's. Measured on the shared machine: 4.8 and 4.4 MB more (two runs) for 358 more frames (about
    # 13 kB a frame: the decoded sound, the aligner's search over the longer speech, the per-frame
    # registrations; on 4K copies of the 384x480 take 8 MB); before the mouth boxes went to the work folder 24 MB (68 kB a frame, a
    # 288x360 mouth box each; 4K: 45 MB).
    x3 = os.path.join(work, "x3.mp4")
    ffmpeg("-stream_loop", "2", "-i", rec, *X264, "-preset", "ultrafast", "-c:a", "aac", x3)
    peaks = []
    for path, loops in ((rec, 1), (x3, 3)):
        prefix = os.path.join(work, "length-x%d" % loops)
        r = run([model_tool, "from-video", path, "--transcript", " ".join([SCRIPT] * loops), "--height", height,
                 "--check-only", prefix])
        rep = json.load(open(prefix + ".report.json")) if r.returncode == 0 else {}
        check(r.returncode == 0 and rep.get("frames", 0) >= 178 * loops,
              "the take x%d: %d frames, peak RSS %.1f MB %s" % (loops, rep.get("frames", 0),
                                                                rep.get("peak_rss_kb", 0) / 1024, r.stderr[-300:]))
        peaks.append(rep.get("peak_rss_kb", 0))
    check(peaks[1] - peaks[0] < 12 * 1024,
          "three times the take: peak RSS %.1f MB more (under 12 MB)" % ((peaks[1] - peaks[0]) / 1024))

    # A phone video: the frames stored sideways, the container saying "turn by 90 degrees".
    sideways, rotated = os.path.join(work, "sideways.mp4"), os.path.join(work, "rotated.mp4")
    ffmpeg("-i", rec, "-vf", "transpose=2", *X264, "-c:a", "copy", sideways)
    ffmpeg("-i", sideways, "-c", "copy", "-metadata:s:v:0", "rotate=90", rotated)
    r = run([model_tool, "from-video", rotated, "--transcript", SCRIPT, "--check-only", rotated[:-4]])
    rep = json.load(open(rotated[:-4] + ".report.json")) if r.returncode == 0 else {}
    check(r.returncode == 0 and rep.get("rotation_degrees") == 90 and rep.get("frame_size") == [288, 360],
          "rotation metadata: the frames are turned upright (rotation 90, 288x360) %s" % r.stderr.strip())

    # An interrupted run: killed while the flows are computed, it leaves no OUTDIR.
    out2 = os.path.join(work, "killed")
    p = subprocess.Popen([model_tool, "from-video", rec, "--transcript", SCRIPT, "--height", height, out2],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    partial = []
    while p.poll() is None and not partial:
        time.sleep(0.2)
        partial = glob.glob(out2 + ".partial-*")
    time.sleep(2)
    p.send_signal(signal.SIGKILL)
    p.wait()
    check(partial != [] and not os.path.exists(out2), "a run killed while building leaves no %s" % out2)
    check(all(run([model_tool, "verify", d]).returncode == 1 for d in partial),
          "what it left (%s) is no valid model" % [os.path.basename(d) for d in partial])

    # Ctrl-C or SIGTERM while building: the run removes its folders and says so.
    out3 = os.path.join(work, "stopped")
    p = subprocess.Popen([model_tool, "from-video", rec, "--transcript", SCRIPT, "--height", height, out3],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    partial = []
    while p.poll() is None and not partial:
        time.sleep(0.2)
        partial = glob.glob(out3 + ".partial-*")
    time.sleep(2)
    p.send_signal(signal.SIGTERM)
    err = p.communicate()[1]
    check(partial != [] and p.returncode == 128 + signal.SIGTERM and
          err.strip().split("\n")[-1] == "miketalk-model: interrupted; no model written",
          "SIGTERM while building: exit status %d, '%s'" % (p.returncode, err.strip().split("\n")[-1]))
    check(glob.glob(out3 + "*") == [], "SIGTERM leaves nothing behind (%s)" % glob.glob(out3 + "*"))
    return 1 if failed() else 0


if __name__ == "__main__":
    sys.exit(main())
