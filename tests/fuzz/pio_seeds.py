#!/usr/bin/env python3
"""Write the seed corpus of fuzz_pio (tests/fuzz/corpus/fuzz_pio/) in the
input layout described at the top of tests/fuzz/fuzz_pio.c: valid samples of
each topic around the default mission, so mutations start from the paths
that convert.  Run from anywhere; rewrites the seed files."""
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "fuzz_pio")
T0 = 1.7e9  # deployment instant, UTC s


def s(text):
    b = text.encode()
    return bytes([len(b)]) + b


def d(*vals):
    return struct.pack("<%dd" % len(vals), *vals)


def wind(station, levels, thermo):
    out = bytes([0]) + s(station) + struct.pack("<I", 7) + d(T0 - 3600.0)
    out += bytes([1 if thermo else 0]) + struct.pack("<H", len(levels))
    for lev in levels:
        out += d(*lev)
    return out


def deployment(alt_m):
    return (bytes([1]) + s("change5") + struct.pack("<I", 1) +
            d(T0, 42.03, 111.36, alt_m, 125.0, -80.0, 70.0))


def track(body, dt_s, alt_m, vel):
    return (bytes([2]) + s(body) + struct.pack("<I", 3) +
            d(T0 + dt_s, 42.031, 111.37, alt_m, *vel, 10.0, 0.5) + s("radar-1") + d(T0))


def main():
    os.makedirs(OUT, exist_ok=True)
    here = os.path.dirname(os.path.abspath(__file__))
    wind_file = os.path.join(here, "..", "..", "deploy", "missions",
                             "siziwang-dec-synthetic.wind")
    levels = []
    with open(wind_file) as f:
        for line in f:
            cols = line.split("#")[0].split()
            if len(cols) == 3:
                levels.append((float(cols[0]), float(cols[1]), float(cols[2]),
                               float("nan"), float("nan")))
    seeds = {
        "wind_synthetic": wind("siziwang", levels, False),
        "wind_thermo": wind("sonde-2", [(1260.0, 5.0, 290.0, 268.0, 87000.0),
                                        (3000.0, 14.0, 280.0, 256.0, 70000.0),
                                        (9000.0, 40.0, 267.0, 225.0, 30800.0)], True),
        "deployment_default": deployment(11000.0),
        "deployment_low": deployment(1500.0),
        "track_capsule": track("capsule", 60.0, 8000.0, (5.0, 2.0, -20.0)),
        "track_cover": track("cover", 30.0, 9000.0, (8.0, 1.0, -40.0)),
        "track_drogue": track("drogue", 120.0, 5000.0, (10.0, 3.0, -30.0)),
    }
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
