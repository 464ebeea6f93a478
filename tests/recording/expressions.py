#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# miketalk-model from-video --expressions on a synthetic recording with known
# expressions and head scale changes (docs/recording.md, "Expressions" and
# "Scale"): the synthetic subject reads the test script with two blinks, a
# brow raise and a glance to each side at known times (render --expressions)
# and the head moving toward and away from the camera by up to 5% (--scale
# 0.05), besides the head motion, drift, noise and x264 of the plain test. The
# expression layers must be found at the right frames, match the subject's
# true renders of them, and the registration (a similarity) must follow the
# scale; marked times must be honoured, and a mark with nothing there refused.
#
# Usage: expressions.py TOOLS_BUILD_DIR SOURCE_DIR WORKDIR
import glob
import json
import os
import shutil
import sys
import time

from recording_checks import SCRIPT, check, run, failed


def truth_frames(path):
    """Per frame: (blink, brow, gaze, scale) from the truth table's last four columns."""
    rows = []
    for line in open(path):
        if not line.startswith("#"):
            rows.append([float(v) for v in line.split("\t")[17:21]])
    return rows


def main():
    build, source, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    model_tool = os.path.join(build, "tools/model/miketalk-model")
    truth_tool = os.path.join(build, "tools/recording-truth/miketalk-recording-truth")
    maker = os.path.join(source, "tools/recording-truth/make_recording.py")
    rec = os.path.join(work, "rec.mp4")
    r = run(["/usr/bin/python3", maker, truth_tool, SCRIPT, rec, "--size", "288x360", "--expressions", "--scale",
             "0.05"])
    check(r.returncode == 0, "the synthetic recording with expressions and scale is made " + r.stderr)
    truth = truth_frames(rec[:-4] + ".truth.tsv")
    scales = [t[3] for t in truth]
    check(max(scales) / min(scales) > 1.08, "the head's scale changes by more than 8%% over the take (%.4f..%.4f)" %
          (min(scales), max(scales)))

    # ---- Found in the recording, and built into the model.
    out = os.path.join(work, "model")
    t0 = time.time()
    r = run(["nice", "-n", "10", model_tool, "from-video", rec, "--transcript", SCRIPT, "--height", "360",
             "--expressions", "--head-scale", out])
    print(r.stdout + r.stderr)
    check(r.returncode == 0 and "; expression layers: gaze-left, gaze-right, brow, blink; report " in r.stdout,
          "from-video --expressions builds the model with all four layers (%.1f s)" % (time.time() - t0))
    v = run([model_tool, "verify", out])
    check(v.returncode == 0 and "4 expression layers with 8 flows" in v.stdout, "verify: " + v.stdout.strip())
    check(glob.glob(out + ".work-*") == [] and glob.glob(out + ".partial-*") == [],
          "no work or partial folder is left behind")
    report = json.load(open(out + ".report.json"))
    found = {e["name"]: e for e in report["expressions"]}
    check(sorted(found) == ["blink", "brow", "gaze-left", "gaze-right"], "the report lists the four layers")
    column = {"blink": 0, "brow": 1, "gaze-left": 2, "gaze-right": 2}
    sign = {"blink": 1, "brow": 1, "gaze-left": -1, "gaze-right": 1}
    for name, e in sorted(found.items()):
        values = [sign[name] * truth[f][column[name]] for f in e["frames"]]
        check(min(values) >= 0.9 and not e["marked"],
              "%s: every frame it is made of (%s, peak %d at %.2f s) shows it at >= 0.9 of full strength (min %.3f)"
              % (name, e["frames"], e["frame"], e["time_s"], min(values)))
    r = run([truth_tool, "evaluate", out + ".report.json", rec[:-4] + ".truth.tsv", out, "--size", "288x360",
             "--pairs", "30"])
    check(r.returncode == 0, "the evaluation runs " + r.stderr)
    m = json.loads(r.stdout)
    print(json.dumps({k: v for k, v in m.items() if k not in ("visemes", "expressions")}, indent=1))
    for e in m["expressions"]:
        print("  %-10s frame %3d  PSNR %.2f dB, in its region %.2f dB (the rest image there: %.2f dB), "
              "registration %.3f px (max %.3f)" % (e["name"], e["frame"], e["psnr"], e["psnr_region"],
                                                   e["psnr_region_rest_image"], e["registration_error_mean_px"],
                                                   e["registration_error_max_px"]))
    for v in m["visemes"]:
        print("  %-5s frame %3d  registration %.3f px (max %.3f)" % (v["viseme"], v["frame"],
                                                                    v["registration_error_mean_px"],
                                                                    v["registration_error_max_px"]))
    # Floors about 1 dB below the figures measured (docs/recording.md).
    region_floor = {"blink": 25.5, "brow": 35.0, "gaze-left": 30.0, "gaze-right": 30.0}
    for e in m["expressions"]:
        check(e["psnr"] >= 34.5, "%s: PSNR against the true render %.2f dB >= 34.5" % (e["name"], e["psnr"]))
        check(e["psnr_region"] >= region_floor[e["name"]] and e["psnr_region"] > e["psnr_region_rest_image"] + 8,
              "%s: in the region it changes %.2f dB >= %.1f, and over 8 dB better than the rest image (%.2f)" %
              (e["name"], e["psnr_region"], region_floor[e["name"]], e["psnr_region_rest_image"]))
    # Registration ceilings from every frame of the take registered as from-video does (robust, similarity;
    # docs/recording.md, "Scale"), not from one run's 16 exemplars. Measured over seeds 1-3 (178 frames each)
    # and with OpenCV's dispatch narrowed to AVX2 (OPENCV_CPU_DISABLE=AVX512F, as on a CPU without AVX-512:
    # byte-identical figures to the native run here; two makes of one seed differ more, their video streams
    # are not the same): the takes' worst frames 0.41-0.62 px at the mouth, their means 0.085-0.112 px
    # (before the change-detection fix: 0.55-1.67 px, seed 1 with 29 frames over 0.5 px; the CI machine's `u`
    # exemplar was 1.18). An exemplar is one of those frames, so its max cannot pass the worst frame's: 0.8 px
    # leaves about the spread between the takes' worst frames (0.2 px) above the worst. The mean of 16
    # exemplars (0.110 in the test's run): per-frame errors spread 0.056-0.075 px (sd), the mean's about
    # 0.02; 0.2 is over 4 of those above the worst take's mean.
    check(m["registration_error_mean_px"] < 0.2,
          "registration error with scale changes, mean %.3f px < 0.2" % m["registration_error_mean_px"])
    check(m["registration_error_max_px"] < 0.8,
          "registration error with scale changes, max %.3f px < 0.8 (the goal of 0.5 is %s in this run; one "
          "frame in 178 of seeds 1 and 3 is over it)"
          % (m["registration_error_max_px"], "met" if m["registration_error_max_px"] < 0.5 else "missed"))
    check(m["psnr_mouth_vs_true_pose_min"] >= 30.0,
          "every exemplar's mouth within 30 dB of the true render of its frame (%.2f)" %
          m["psnr_mouth_vs_true_pose_min"])

    # ---- Marked times: each layer from the event nearest its mark.
    marked = os.path.join(work, "marked")
    r = run(["nice", "-n", "10", model_tool, "from-video", rec, "--transcript", SCRIPT, "--height", "360",
             "--check-only", "--head-scale", "--blink", "1.55", "--brow", "2.6", "--gaze-left", "4.0", "--gaze-right", "5.9",
             marked])
    check(r.returncode == 0, "from-video with marked times " + r.stderr.strip())
    check(glob.glob(marked + ".work-*") == [], "--check-only leaves no work folder behind")
    found = {e["name"]: e for e in json.load(open(marked + ".report.json"))["expressions"]}
    check(found.get("blink", {}).get("marked") is True and 36 <= found["blink"]["frame"] <= 41,
          "--blink 1.55 takes the first blink (frames 37-40), not the one the search takes unmarked (the second, "
          "frames 117-120): frame %s" % found.get("blink", {}).get("frame"))
    check(all(found.get(n, {}).get("marked") is True for n in ("brow", "gaze-left", "gaze-right")),
          "the other marked layers are marked in the report")
    r = run([model_tool, "from-video", rec, "--transcript", SCRIPT, "--height", "360", "--check-only",
             "--head-scale", "--brow", "1.0", os.path.join(work, "nobrow")])
    line = r.stderr.strip().split("\n")[-1]
    check(r.returncode == 1 and line.startswith("miketalk-model: --brow 1.00: no brow within 0.4 s of the time "
                                                "given: the brows never rise by more than ") and
          line.endswith(" px near the time given; give the time (seconds into the recording) where it is at its "
                        "strongest"), "a mark with no brow raise near it is refused: " + line)
    return 1 if failed() else 0


if __name__ == "__main__":
    sys.exit(main())
