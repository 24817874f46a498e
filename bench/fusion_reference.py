#!/usr/bin/env python3
"""x-io Fusion (PyPI `imufusion`) on the same samples as headingd's attitude
benchmark, given the TRUE magnetometer calibration: the side-by-side row of
the README's attitude table.

    pip install imufusion numpy
    cargo run --release -- bench fusion-input --scenario drive --seed 1 --output /tmp/drive1.csv
    python3 bench/fusion_reference.py /tmp/drive1.csv [/tmp/drive2.csv ...]

Fusion's body axes are the sensor's (ours: x forward, y left, z up), earth
convention NWU; its pitch is positive nose down (rotation about +y, left),
so ours is its negative, and its yaw is counter-clockwise, so heading is
its negative. Prints heading and pitch/roll errors for several gains; the
library's default gain is 0.5.
"""
import csv
import math
import sys

import imufusion
import numpy as np


def wrap(a):
    return (a + 180.0) % 360.0 - 180.0


def run(rows, rate, gain):
    # imufusion 1.3: settings are attributes; the library's defaults
    # (README) but for the gain under test
    s = imufusion.AhrsSettings()
    s.convention = imufusion.CONVENTION_NWU
    s.gain = gain
    s.gyroscope_range = 2000.0
    s.acceleration_rejection = 10.0
    s.magnetic_rejection = 10.0
    s.rejection_timeout = 5.0
    s.sample_rate = float(rate)
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(s)
    ahrs.set_sample_period(1.0 / rate)
    bs = imufusion.BiasSettings()
    bs.sample_rate = float(rate)
    bias = imufusion.Bias()
    bias.set_settings(bs)
    errs, pe, re = [], [], []
    for r in rows:
        g = np.array([r["gyro_x"], r["gyro_y"], r["gyro_z"]])
        g = bias.update(g)
        a = np.array([r["acc_x"], r["acc_y"], r["acc_z"]])
        m = np.array([r["mag_x"], r["mag_y"], r["mag_z"]])
        ahrs.update(g, a, m)
        roll, pitch, yaw = imufusion.quaternion_to_euler(ahrs.get_quaternion())
        errs.append(wrap(-yaw - r["mheading"]))
        pe.append(-pitch - r["pitch"])
        re.append(wrap(roll - r["roll"]))
    rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))
    return rms(errs), max(abs(x) for x in errs), rms(pe), rms(re)


def main():
    files = sys.argv[1:]
    if not files:
        print(__doc__)
        sys.exit(2)
    data = []
    for f in files:
        with open(f) as fh:
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)]
        rate = round(1.0 / (rows[1]["t_s"] - rows[0]["t_s"]))
        data.append((rows, rate))
    print("| gain | heading RMS | heading max | pitch RMS | roll RMS |")
    print("|---|---|---|---|---|")
    for gain in [0.5, 0.2, 0.1, 0.05, 0.02, 1.0]:
        res = [run(rows, rate, gain) for rows, rate in data]
        med = lambda i: sorted(x[i] for x in res)[len(res) // 2]
        print(
            f"| {gain}{' (default)' if gain == 0.5 else ''} | {med(0):.2f} | {max(x[1] for x in res):.2f} | {med(2):.2f} | {med(3):.2f} |"
        )


if __name__ == "__main__":
    main()
