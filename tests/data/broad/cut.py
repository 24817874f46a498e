#!/usr/bin/env python3
"""Cuts the bundled BROAD trials from the dataset's files, rows unchanged.

    python3 tests/data/broad/cut.py ../shared/data/broad

Each output keeps the header and the rows with t_s below the cut, gzipped
without a name or time stamp so the same input gives the same bytes.
"""
import gzip
import os
import sys

# trial, seconds kept: the rest before the movement, and the part of the
# movement the bundled tests judge
CUTS = [
    ("01_undisturbed_slow_rotation_A", 90.0),
    ("12_undisturbed_slow_translation_C", 90.0),
    ("32_disturbed_attached_magnet_1cm", 115.0),
]


def main(src):
    here = os.path.dirname(os.path.abspath(__file__))
    for name, keep_s in CUTS:
        with gzip.open(os.path.join(src, name + ".csv.gz"), "rt") as f:
            lines = f.read().splitlines(keepends=True)
        kept = [lines[0]] + [l for l in lines[1:] if float(l.split(",", 1)[0]) < keep_s]
        out = os.path.join(here, "%s_first%ds.csv.gz" % (name, keep_s))
        with open(out, "wb") as raw:
            with gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0, compresslevel=9) as g:
                g.write("".join(kept).encode())
        print("%s: %d rows" % (out, len(kept) - 1))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "../shared/data/broad")
