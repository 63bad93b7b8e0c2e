#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_mio and fuzz_safety (layouts in their
headers): a few plausible pipelines and helicopters, numbers as raw doubles
(selector 0), so the fuzzer starts past the validators."""
import os, struct, sys

here = os.path.dirname(os.path.abspath(__file__))

def raw(v): return b'\x00' + struct.pack('<d', v)
def u8(v): return struct.pack('<B', v)
def u16(v): return struct.pack('<H', v)
def u32(v): return struct.pack('<I', v)
def s(t): return u8(len(t)) + t.encode()

def contain(state, r, pad=b''):
    """Containment radii of a level of envelope r: at 0.5, 0.9, 0.97 (both
    bounds formed) and 0.9973 (no upper bound: state 1), reached levels only."""
    if state != 0:
        return u8(0)
    out = u8(4)
    for p, f, hi, hs in ((0.5, 0.3, 0.35, 0), (0.9, 0.5, 0.6, 0), (0.97, 0.6, 0.7, 0),
                         (0.9973, 0.8, float('nan'), 1)):
        out += raw(p) + raw(f * r) + u8(0) + raw(0.9 * f * r) + u8(hs) + raw(hi * r) + pad
    return out

def levels_mio(n, passed_above=None):
    out = b''
    for k in range(n):
        state = 2 if k == n - 1 else (1 if passed_above is not None and k >= passed_above else 0)
        r = 3000.0 - 25.0 * k
        out += u8(state) + u8(200) + raw(r) + raw(600.0 - 5.0 * k) + raw(100.0)
        out += raw(5000.0 - 40.0 * k) + raw(-300.0) + raw(300.0) + contain(state, r, u16(498))
    return out

def sample_size(adaptive=False):
    """FlightPipeline.samples and the sample size: a fixed N of 500, or an
    adaptive run that stopped at max_samples (the 0.97 radius's width 0.041
    at the capsule's 2000 m, target 0.03) in 3 batches."""
    b = u16(1250 if adaptive else 500)
    if not adaptive:
        return b + u8(0) + u8(0) + u8(0) + u16(1) + raw(float('nan')) * 2 + u8(0) \
            + raw(float('nan')) + u16(0) + raw(float('nan')) + s('') + raw(float('nan'))
    return b + u8(1) + u8(3) + u8(1) + u16(3) + raw(0.03) + raw(0.97) + u8(1) + raw(2.0) \
        + u16(1250) + raw(0.041) + s('capsule') + raw(2000.0)

def mio(n, passed_above=None, definition=0, adaptive=False):
    b = s('capsule') + u32(7) + u8(0) + raw(0.0) + raw(50.0) + raw(42.0) + raw(111.0) + raw(1260.0)
    b += raw(535.0) + raw(12420.0) + raw(-297.0) + raw(610.0) + u16(n) + levels_mio(n, passed_above)
    b += u8(2) + raw(300.0) + raw(20.0) + raw(1000.0) + raw(2000.0) + raw(0.01)
    b += raw(310.0) + raw(25.0) + raw(900.0) + raw(2100.0) + raw(0.02)
    b += raw(2000.0) + raw(100.0) + sample_size(adaptive)
    b += u8(definition) + raw(0.97)
    b += s('heli-1') + raw(-10.0) + raw(42.1) + raw(111.4) + raw(3200.0)
    b += raw(2000.0) + raw(50.0) + raw(-3.0) + raw(1e9)
    return b

def body(n, passed_above=None):
    b = u8(1) + u8(0) + u8(200) + raw(0.0) + raw(50.0) + u8(200) + u8(200) + u8(n)
    for k in range(n):
        state = 2 if k == n - 1 else (1 if passed_above is not None and k >= passed_above else 0)
        r = 3000.0 - 25.0 * k
        b += u8(state) + u8(200) + raw(r) + raw(600.0 - 5.0 * k) + raw(100.0)
        b += raw(5000.0 - 40.0 * k) + raw(0.0) + raw(150.0) + contain(state, r)
    return b

def safety(nb, e, n, up, t, passed_above=None, definition=0, p=0.97):
    b = u8(nb) + b''.join(body(40, passed_above) for _ in range(nb))
    b += raw(e) + raw(n) + raw(up) + u8(200) + raw(t) + raw(max(t, 60.0)) + raw(1000.0) + raw(5.0)
    b += u8(definition) + raw(p)
    return b

seeds = {
    'fuzz_mio': {'plan': mio(30), 'tracked': mio(30, passed_above=12), 'empty': mio(0),
                 'containment': mio(30, definition=1), 'adaptive': mio(30, adaptive=True)},
    'fuzz_safety': {
        'at_risk': safety(1, 2500.0, 0.0, 1500.0, 60.0),
        'safe_by_distance': safety(3, 40000.0, 0.0, 1500.0, 60.0),
        'safe_by_time': safety(2, 2500.0, 0.0, 1500.0, 700.0),
        'passed': safety(1, 2500.0, 0.0, 3500.0, 400.0, passed_above=25),
        # between the 0.97 upper bound and the envelope: safe under it
        'containment_0.97': safety(1, 2000.0 + 1000.0, 0.0, 1500.0, 60.0, definition=1),
        # no upper bound at 0.9973: no data
        'containment_no_bound': safety(1, 2500.0, 0.0, 1500.0, 60.0, definition=1, p=0.9973),
    },
}
for target, files in seeds.items():
    d = os.path.join(here, 'corpus', target)
    os.makedirs(d, exist_ok=True)
    for name, data in files.items():
        with open(os.path.join(d, name), 'wb') as f:
            f.write(data)
print('seeds written', file=sys.stderr)
