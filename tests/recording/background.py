#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# miketalk-model from-video --background on ground truth (docs/recording.md,
# "The head mask"): the synthetic subject reads the test script with a still
# camera, its head moving over the unmoved backdrop, with the plate of the
# empty scene beside it (make_recording.py --still-camera); the model built
# with --background has a head mask, measured against the head's true matte
# (IoU), and head motion, measured against the subject rendered with its head
# truly moved (miketalk-recording-truth evaluate, in the model's geometry).
# Then the bad backgrounds, each with its exact message.
#
# Usage: background.py TOOLS_BUILD_DIR SOURCE_DIR WORKDIR [SEED]
import json
import os
import shutil
import sys
import time

from recording_checks import SCRIPT, check, run, ffmpeg, failed


def main():
    build, source, work = sys.argv[1:4]
    seed = sys.argv[4] if len(sys.argv) > 4 else "1"
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    model_tool = os.path.join(build, "tools/model/miketalk-model")
    truth_tool = os.path.join(build, "tools/recording-truth/miketalk-recording-truth")
    maker = os.path.join(source, "tools/recording-truth/make_recording.py")
    rec = os.path.join(work, "rec.mp4")
    plate = rec[:-4] + ".empty.png"
    r = run(["/usr/bin/python3", maker, truth_tool, SCRIPT, rec, "--size", "288x360", "--seed", seed,
             "--still-camera"])
    check(r.returncode == 0 and os.path.exists(plate), "the still-camera recording and its empty plate are made " +
          r.stderr)

    out = os.path.join(work, "model")
    t0 = time.time()
    r = run(["nice", "-n", "10", model_tool, "from-video", rec, "--transcript", SCRIPT, "--height", "360",
             "--background", plate, out])
    check(r.returncode == 0, "from-video --background builds the model (%.1f s) %s" % (time.time() - t0, r.stderr))
    info = run([model_tool, "verify", out])
    check(info.returncode == 0 and "head mask and background" in info.stdout,
          "verify passes and names the head mask and background (%s)" % info.stdout.strip())
    rep = json.load(open(out + ".report.json"))
    r = run([truth_tool, "evaluate", out + ".report.json", rec[:-4] + ".truth.tsv", out, "--size", "288x360",
             "--pairs", "30", "--timeline", rec[:-4] + ".timeline"])
    check(r.returncode == 0, "the evaluation runs " + r.stderr)
    m = json.loads(r.stdout)
    keys = ["head_mask_iou", "head_mask_pixels", "head_mask_true_pixels", "head_mask_coverage_error",
            "head_motion_psnr", "head_motion_psnr_unmoved", "head_motion_psnr_head", "head_motion_psnr_head_unmoved",
            "head_motion_psnr_head_min", "psnr_mouth_vs_true_pose_min", "psnr_mouth_vs_true_pose_mean",
            "psnr_image_vs_true_pose_mean", "morph_psnr_model", "flow_epe_model", "registration_error_max_px"]
    print("seed %s: %s; the frame differing from the plate: %.3f" % (
        seed, ", ".join("%s %s" % (k, m[k]) for k in keys), rep["background_differing_share"]))
    # Floors from seeds 1, 2 and 3, one run each (docs/recording.md, "The head mask"), each a margin of
    # about the spread or more below the lowest: IoU 0.9727 / 0.9724 / 0.9705; head motion over the
    # frame 36.43 / 36.10 / 36.59 dB against 23.34 / 23.18 / 23.43 unmoved; its worst case on the head
    # 33.93 / 33.88 / 34.10 dB; the exemplars' worst mouth box 31.61 / 30.79 / 32.01 dB (spread 1.2 dB).
    check(m["head_mask_iou"] >= 0.96, "the head mask against the true matte: IoU >= 0.96 (measured 0.970-0.973)")
    check(m["head_motion_psnr"] >= 35.0 and m["head_motion_psnr"] - m["head_motion_psnr_unmoved"] >= 10,
          "head motion against the truly moved head: >= 35 dB over the frame and >= 10 dB better than not "
          "moving (measured 36.1-36.6 against 23.2-23.4 dB)")
    check(m["head_motion_psnr_head_min"] >= 32.5,
          "every head-motion case >= 32.5 dB on the head (measured min 33.9-34.1)")
    check(m["psnr_mouth_vs_true_pose_min"] >= 29.5,
          "every exemplar's mouth box against its true render >= 29.5 dB, the neck behind it the plate's "
          "(measured min 30.8-32.0)")

    # ---- Bad backgrounds, each with its exact message (--check-only: no model).
    def refused(background, expected, what):
        r = run([model_tool, "from-video", rec, "--transcript", SCRIPT, "--check-only", "--background", background,
                 os.path.join(work, "bad")], timeout=300)
        line = r.stderr.strip().split("\r")[-1].split("\x1b[K")[-1]
        check(r.returncode == 1 and line == "miketalk-model: " + expected, what + " (got: %s)" % line)

    small = os.path.join(work, "small.png")
    ffmpeg("-i", plate, "-vf", "scale=144:180", small)
    refused(small, small + ": the background is 144x180 but the recording's frames are 288x360; shoot the empty "
            "scene with the recording's camera, resolution and position", "a background of another size")
    other = os.path.join(work, "other.png")  # another scene: a test card
    ffmpeg("-f", "lavfi", "-i", "testsrc=size=288x360:rate=1", "-frames:v", "1", other)
    r = run([model_tool, "from-video", rec, "--transcript", SCRIPT, "--check-only", "--background", other,
             os.path.join(work, "bad")], timeout=300)
    line = r.stderr.strip().split("\r")[-1].split("\x1b[K")[-1]
    prefix = "miketalk-model: " + other + ": the background differs from the recording's first frame almost " \
        "everywhere ("
    suffix = "% of the picture); it must show the recording's scene, without the person, from the same camera " \
        "position and with the same light"
    check(r.returncode == 1 and line.startswith(prefix) and line.endswith(suffix),
          "a background of another scene (got: %s)" % line)
    first = os.path.join(work, "first.png")  # the recording's own first frame: the person is in it
    ffmpeg("-i", rec, "-frames:v", "1", first)
    refused(first, first + ": the background does not differ from the recording where the face is; it must show "
            "the scene without the person (docs/recording.md, the head mask)", "a background with the person in it")
    junk = os.path.join(work, "junk.png")
    open(junk, "w").write("not an image")
    refused(junk, junk + ": the background is neither an image nor a video OpenCV can read; give a PNG or JPEG of "
            "the empty scene, or a short video of it", "a background OpenCV cannot read")
    return 1 if failed() else 0


if __name__ == "__main__":
    sys.exit(main())
