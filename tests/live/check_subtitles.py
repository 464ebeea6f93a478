#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Runs a subtitle example (examples/subtitles.c or .py) and checks its output
exactly: one "<seconds> <word>" line per word, the words in the order of the
texts, the times non-decreasing, and exit status 0 (it stopped by itself after
the last text). A hang is caught by meson's timeout, not by a timer here."""
import subprocess
import sys

# The third: non-ASCII words reach word-texts whole (they used to come as
# single bytes of their UTF-8, and subtitles.py died on UnicodeDecodeError).
TEXTS = ["Hello there, viewers.", "The face speaks 21 words.", "A caf\u00e9 in Z\u00fcrich."]
WORDS = ["Hello", "there", "viewers", "The", "face", "speaks", "twenty", "one", "words",
         "A", "caf\u00e9", "in", "Z\u00fcrich"]


def main(argv):
    command = argv[1:] + TEXTS
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, encoding="utf-8",
                            check=False)
    if result.returncode != 0:
        print(f"{command} exited with {result.returncode}\n{result.stderr}")
        return 1
    lines = [l for l in result.stdout.splitlines() if l.strip()]
    times = [float(l.split(" ", 1)[0]) for l in lines]
    words = [l.split(" ", 1)[1] for l in lines]
    ok = True
    if words != WORDS:
        print(f"words {words}\nexpected {WORDS}")
        ok = False
    if times != sorted(times):
        print(f"times not in order: {times}")
        ok = False
    print(result.stdout)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
