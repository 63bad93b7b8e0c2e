#!/usr/bin/env python3
"""Seeds of fuzz_sio and fuzz_dio (tests/fuzz/corpus/): inputs in each
target's byte layout that reach the accepting paths (an advisory at risk,
one without data, a route, a node status, a track inside every limit).
Run from the repository: python3 tests/fuzz/consumer_seeds.py"""
import os
import struct

def u8(v): return struct.pack('<B', v)
def u16(v): return struct.pack('<H', v & 0xffff)
def u32(v): return struct.pack('<I', v & 0xffffffff)
def s(t): b = t.encode(); return u8(len(b)) + b
def num(value, scale):
    """fz_num: selector k in 2..7 gives int16 * scale * k (the first that fits)."""
    for k in range(2, 8):
        i = int(round(value / (scale * k)))
        if -32768 <= i <= 32767:
            return u8(k) + struct.pack('<h', i)
    raise ValueError(value)

def advisory(overall, verdicts, heli):
    b = u8(overall) + u8(1) + num(0.97, 0.001) + u8(len(verdicts))
    for k, v in enumerate(verdicts):
        b += s(['capsule', 'cover', 'drogue', 'p4', 'p5'][k]) + u8(v) + s('reason %d' % k)
        b += num(2000, 1.0) + num(10.0 * (k + 1), 0.1) + num(500 + 300 * k, 1.0)
        b += num(1000, 1.0) + num(-500 + 300 * k, 1.0) + num(45.0 + 60 * k, 0.01)
    return b + s(heli) + u32(0) + u32(77) + num(241, 1.0)

def route(status):
    b = s('heli-1') + u32(3) + u8(status) + s('route') + num(10, 1.0) + num(-100, 1.0) + u8(1)
    b += num(42.1, 0.01) + num(111.2, 0.01) + num(42.0, 0.01) + num(111.4, 0.01)
    b += num(268.0, 0.1) + num(120, 1.0) + num(600, 1.0) + num(30, 1.0)
    return b

def node(n_rej):
    b = s('predictor') + num(10, 1.0) + s('OK') + s('system') + u32(12) + u32(34) + u32(0)
    b += u8(n_rej)
    for i in range(n_rej):
        b += s('reason_%d' % i) + u32(i + 1)
    return b + s('pipelines up to seq 9')

def track(dalt, ve, sigma):
    return (s('capsule') + num(-20, 1.0) + num(0.0, 0.001) + num(0.0, 0.001) + num(dalt, 1.0)
            + num(ve, 0.1) + num(0.0, 0.1) + num(-9.0, 0.1) + num(sigma, 0.01) + num(0.5, 0.001))

seeds = {
    'fuzz_sio': {
        'at_risk': advisory(2, [1, 2, 2], 'heli-2'),
        'no_data': advisory(3, [0, 3], 'sar-1'),
        'five_bodies': advisory(1, [1, 1, 1, 1, 1], 'heli-3'),
        'empty': b'',
    },
    'fuzz_dio': {
        'route_ok': route(0) + node(3) + track(3500, 5.0, 50.0),
        'no_route': route(1) + node(0) + track(100, -20.0, 0.5),
        'many_rejects': route(0) + node(36) + track(30000, 399.0, 1500.0),
        'empty': b'',
    },
}
for target, files in seeds.items():
    d = os.path.join('tests', 'fuzz', 'corpus', target)
    os.makedirs(d, exist_ok=True)
    for name, data in files.items():
        with open(os.path.join(d, name), 'wb') as f:
            f.write(data)
