#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# vismorph's speed, measured side by side in one run (a benchmark, not a test;
# `meson test -C BUILD --benchmark` or run it directly in `meson devenv`):
#   A  festivalsrc ! fakesink                          (the speech alone)
#   B  festivalsrc ! vismorph ! fakesink               (real-time factor, goal >= 20x; defaults: shutter 0,
#                                                       coarticulation 0.5, the living face on,
#                                                       render-threads 0 = 2 on two cores)
#   B1 the same with render-threads=1 (each frame rendered in turn, its rows split over the cores:
#      vismorph before render threads), side by side with B
#   B0 the same with coarticulation=0 (the pairwise plan), side by side with B
#   BS the same with shutter=0.5 (motion blur), side by side with B
#   BF the same with the living face off (blinks, brows, gaze false, head-motion 0): B / BF is what the
#      living face costs (docs/living-face.md)
#   P  the same in the paper's mode (max-displacement=3 schedule=linear shutter=0 coarticulation=0,
#                                                       living face off): its speech length
#   C  festivalsrc ! vismorph ! x264enc ! mp4mux ! filesink   (pipeline 1)
#   D  videotestsrc (same caps and frame count) ! x264enc ! mp4mux ! filesink
# and prints B's and B0's real-time factors (wall clock) and the CPU seconds of
# A, B, B1, B0, BF and BS (user + sys of gst-launch and its children, from bash's
# `time`: other processes on a shared machine inflate the wall clock, much
# less this; the Festival helper's own synthesis is not in it), the speech-length ratio (output
# audio / input audio, from vismorph's plan messages) at the defaults and in
# the paper's mode, and what vismorph adds to the encode-bound pipeline:
# C / D - 1 (goal <= 25%).
# Usage: bench-vismorph.sh [SECONDS_OF_SPEECH (default 60)] [WORKDIR]
set -euo pipefail
want=${1:-60}
work=${2:-$(mktemp -d)}
mkdir -p "$work"
# About 2.5 words a second: repeat a paragraph until it is long enough.
para="Peter Piper picked a peck of pickled peppers. Bob bought a big blue map in May. \
The quick brown fox jumps over the lazy dog while we watch the show. \
Where are you going with all those shiny apples this morning?"
text=""
words=0
while [ $words -lt $((want * 5 / 2)) ]; do text="$text $para"; words=$(echo "$text" | wc -w); done

# Wall-clock seconds of a command (awk for arithmetic: no bc or time needed).
now() { date +%s.%N; }
secs() { local t0 t1; t0=$(now); "$@" > /dev/null; t1=$(now); awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'; }
calc() { awk "BEGIN { printf \"%.3f\", $1 }"; }
# timed LOG CMD...: runs CMD with its stdout in LOG; sets `wall` (s) and `cpu`
# (user + sys s of CMD and its children).
timed() {
  local log=$1 t0 t1 c
  shift
  t0=$(now)
  c=$( { TIMEFORMAT='%U %S'; time "$@" > "$log" 2> /dev/null; } 2>&1 )
  t1=$(now)
  wall=$(calc "$t1 - $t0")
  cpu=$(awk -v u="${c% *}" -v s="${c#* }" 'BEGIN { printf "%.2f", u + s }')
}

echo "text: $words words; work dir $work"
timed /dev/null gst-launch-1.0 -q festivalsrc text="$text" ! fakesink
ta=$wall cpua=$cpu
# Sums over vismorph's plan messages: frames, output ns, input and output samples, framerate.
planSums() {
  grep -o 'miketalk/vismorph-plan.*' "$1" | awk '
  { for (i = 1; i <= NF; i++) {
      if ($i ~ /^frames=/) { sub(/.*\)/, "", $i); sub(/[,;]/, "", $i); f += $i }
      if ($i ~ /^duration=/) { sub(/.*\)/, "", $i); sub(/[,;]/, "", $i); d += $i }
      if ($i ~ /^input-samples=/) { sub(/.*\)/, "", $i); sub(/[,;]/, "", $i); a += $i }
      if ($i ~ /^output-samples=/) { sub(/.*\)/, "", $i); sub(/[,;]/, "", $i); o += $i }
      if ($i ~ /^framerate=/) { sub(/.*\)/, "", $i); sub(/[,;]/, "", $i); split($i, r, "/"); n = r[1]; m = r[2] } } }
  END { print f, d, a, o, n, m }'
}
log="$work/plan.log"
timed "$log" gst-launch-1.0 -m festivalsrc text="$text" ! vismorph ! fakesink
tb=$wall cpub=$cpu
timed /dev/null gst-launch-1.0 -q festivalsrc text="$text" ! vismorph render-threads=1 ! fakesink
tb1=$wall cpub1=$cpu
timed /dev/null gst-launch-1.0 -q festivalsrc text="$text" ! vismorph coarticulation=0 ! fakesink
tbc=$wall cpubc=$cpu
timed "$work/plan-shutter.log" gst-launch-1.0 -m festivalsrc text="$text" ! vismorph shutter=0.5 ! fakesink
tb0=$wall cpubs=$cpu
timed "$work/plan-still.log" gst-launch-1.0 -m festivalsrc text="$text" ! vismorph blinks=false brows=false gaze=false \
  head-motion=0 ! fakesink
tbf=$wall cpubf=$cpu
gst-launch-1.0 -m festivalsrc text="$text" ! vismorph max-displacement=3 schedule=linear shutter=0 coarticulation=0 blinks=false brows=false gaze=false head-motion=0 ! fakesink \
  > "$work/plan-paper.log"
read -r frames dur_ns in_samples out_samples fps_n fps_d < <(planSums "$log")
read -r _ paper_ns paper_in paper_out _ _ < <(planSums "$work/plan-paper.log")
caps=$(gst-launch-1.0 -v festivalsrc text="Hi" ! vismorph ! fakesink 2>/dev/null | grep -o 'vismorph0.GstPad:src: caps = .*' | head -1)
width=$(echo "$caps" | grep -o 'width=(int)[0-9]*' | grep -o '[0-9]*$')
height=$(echo "$caps" | grep -o 'height=(int)[0-9]*' | grep -o '[0-9]*$')
tc=$(secs gst-launch-1.0 -q festivalsrc text="$text" ! vismorph ! x264enc ! mp4mux ! filesink location="$work/c.mp4")
td=$(secs gst-launch-1.0 -q videotestsrc num-buffers="$frames" ! \
     "video/x-raw,format=I420,width=$width,height=$height,framerate=$fps_n/$fps_d" ! x264enc ! mp4mux ! \
     filesink location="$work/d.mp4")
speech=$(calc "$dur_ns / 1000000000")
printf 'output: %.1f s of speech, %d frames at %s/%s fps, %sx%s\n' "$speech" "$frames" "$fps_n" "$fps_d" "$width" "$height"
printf 'A festivalsrc ! fakesink:                     %6.2f s  cpu %6.2f s\n' "$ta" "$cpua"
printf 'B festivalsrc ! vismorph ! fakesink:          %6.2f s  cpu %6.2f s  real-time factor %.1fx (goal >= 20x; defaults, shutter 0)\n' \
  "$tb" "$cpub" "$(calc "$speech / $tb")"
printf 'B1 the same, render-threads=1:                %6.2f s  cpu %6.2f s  real-time factor %.1fx (B1 / B = %.2f wall, %.2f cpu)\n' \
  "$tb1" "$cpub1" "$(calc "$speech / $tb1")" "$(calc "$tb1 / $tb")" "$(calc "$cpub1 / $cpub")"
printf 'B0 the same, coarticulation=0:                %6.2f s  cpu %6.2f s  real-time factor %.1fx (B / B0 = %.2f)\n' \
  "$tbc" "$cpubc" "$(calc "$speech / $tbc")" "$(calc "$tb / $tbc")"
printf 'BF the same, living face off:                 %6.2f s  cpu %6.2f s  real-time factor %.1fx (B takes %.2fx BF'"'"'s time)\n' \
  "$tbf" "$cpubf" "$(calc "$speech / $tbf")" "$(calc "$tb / $tbf")"
printf 'BS the same, shutter=0.5:                     %6.2f s  cpu %6.2f s  real-time factor %.1fx\n' "$tb0" "$cpubs" \
  "$(calc "$speech / $tb0")"
printf 'speech length out/in: default %.4f, paper mode %.4f (%.1f s)\n' \
  "$(calc "$out_samples / $in_samples")" "$(calc "$paper_out / $paper_in")" "$(calc "$paper_ns / 1000000000")"
printf 'C pipeline 1 (x264enc ! mp4mux):              %6.2f s\n' "$tc"
printf 'D videotestsrc, same caps and frames:         %6.2f s  vismorph adds %.0f%% (goal <= 25%%)\n' "$td" "$(calc "($tc / $td - 1) * 100")"
