#!/usr/bin/env python3
"""Write the seed corpus of fuzz_rio (tests/fuzz/corpus/fuzz_rio/) in the
input layout described at the top of tests/fuzz/fuzz_rio.c: requests (valid,
future, empty id) and routes around a hand-made capsule circle (first,
kept, no route, no data, three bodies) and raw candidates, so mutations
start from the paths that convert.  Numbers are written as raw doubles
(fz_num selector 0).  Run from anywhere; rewrites the seed files."""
import math
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "fuzz_rio")


def s(text):
    b = text.encode()
    return bytes([len(b)]) + b


def num(*vals):
    return b"".join(bytes([0]) + struct.pack("<d", v) for v in vals)


def u8(v):
    return bytes([v])


def request(hid, offset_s, skew_s):
    return u8(0) + s(hid) + struct.pack("<I", 5) + num(offset_s, skew_s)


# the capsule 1 km around the landing point 12 km east (safe at 400 s)
CAPSULE = (12000.0, 150.0, 1000.0, 400.0)
LANDING = (12000.0, 150.0, 523.5, 601.25)


def planned(bodies, heli, kept, margin, no_data=False):
    out = u8(1) + u8(len(bodies) - 1)
    for b in bodies:
        out += num(*b)
    out += num(*LANDING) + u8(1 if heli else 0)
    out += num(*(heli or (0.0, 0.0, 100.0)))
    return out + num(kept, margin) + u8(1 if no_data else 0)


def candidate(valid, why, bearing, start, dist, depart, transit):
    v = 72.2
    heading = (bearing + 180.0) % 360.0
    return (u8(1 if valid else 0) + s(why) +
            num(bearing, heading, start[0], start[1], dist, dist / v, depart, depart + dist / v,
                1.5e7, math.nan, transit[0], transit[1], transit[1] / v))


def raw(choice):
    route = candidate(True, "", 30.0, (12500.0, 1016.0), 1000.0, 400.0, (100.0, 5160.0))
    east = candidate(True, "", 90.0, (13000.0, 150.0), 1000.0, 400.0, (100.0, 6083.0))
    return u8(2) + u8(choice) + route + east + num(*LANDING) + u8(1)


def main():
    os.makedirs(OUT, exist_ok=True)
    heli = (12000.0, 6150.0, 100.0)
    seeds = {
        "request_valid": request("heli-1", -0.5, 1.0),
        "request_future": request("heli-1", 10.0, 1.0),
        "request_empty_id": request("", -0.5, 1.0),
        "route_first": planned([CAPSULE], heli, math.nan, 20.0),
        "route_kept": planned([CAPSULE], heli, 30.0, 20.0),
        "route_replaced": planned([CAPSULE], heli, 150.0, 20.0),
        "route_none": planned([CAPSULE], (12000.0, 650.0, 100.0), 30.0, 20.0),
        "route_no_data": planned([CAPSULE], heli, math.nan, 20.0, no_data=True),
        "route_request_only": planned([CAPSULE], None, math.nan, 20.0),
        "route_three_bodies": planned([CAPSULE, (15300.0, 400.0, 600.0, 450.0),
                                       (25400.0, 100.0, 3000.0, 850.0)], heli, math.nan, 20.0),
        "raw_kept": raw(1),
        "raw_none": raw(4),
    }
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
