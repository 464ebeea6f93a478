#!/usr/bin/env python3
"""Renders the in-between frames of the default model's viseme pairs with
miketalk-synth and writes the intermediates list that `miketalk-model build
--intermediates` reads (docs/model-format.md, "Building").

usage: render_intermediates.py SYNTH VISEMES_TXT STEPS JOBS OUT_LIST

For every unordered pair of the visemes in VISEMES_TXT, `SYNTH frames A B
STEPS DIR` renders the frames at lerp(A, B, k/STEPS); frames 1..STEPS-1 are
listed (0 and STEPS are the visemes themselves). The builder uses them in
both directions. The frames are deterministic renders, so the list and the
frames are the same bytes on every build; JOBS only changes the wall time.
"""
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor


def main():
    synth, visemes_txt, steps, jobs, out_list = sys.argv[1:6]
    steps, jobs = int(steps), max(1, int(jobs))
    with open(visemes_txt, encoding='utf-8') as f:
        visemes = [line.split('\t')[0] for line in f.read().splitlines() if line]
    out_dir = os.path.dirname(os.path.abspath(out_list))
    pairs = [(a, b) for k, a in enumerate(visemes) for b in visemes[k + 1:]]

    def frame_dir(a, b):
        return 'frames/%02d-%02d' % (visemes.index(a), visemes.index(b))

    def render(pair):
        a, b = pair
        subprocess.run([synth, 'frames', a, b, str(steps), os.path.join(out_dir, frame_dir(a, b))],
                       check=True, stdout=subprocess.DEVNULL)

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        list(pool.map(render, pairs))
    digits = max(2, len(str(steps)))
    lines = []
    for a, b in pairs:
        for k in range(1, steps):
            lines.append('%s\t%s\t%s/%0*d.png\n' % (a, b, frame_dir(a, b), digits, k))
    with open(out_list, 'w', encoding='utf-8') as f:
        f.writelines(lines)


if __name__ == '__main__':
    main()
