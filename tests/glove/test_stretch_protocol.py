"""Stretch-glove framing: round trip, CRC, resync after garbage, sequence gaps (hypothesis)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspsim.glove import stretch_protocol as sp


def _counts(k, start=0):
    return (np.arange(start, start + k)[:, None] * 7 + np.arange(9)[None] * 1000) % 65536


def test_round_trip_and_crc_known_value():
    assert sp.crc8(b"123456789") == 0xF4  # CRC-8/SMBus check value
    data = sp.encode_frames(250, _counts(20))
    assert len(data) == 20 * sp.FRAME_SIZE == 440
    assert data == b"".join(sp.encode_frame(250 + i, c) for i, c in enumerate(_counts(20)))
    parser = sp.StretchFrameParser()
    out = parser.feed(data)
    assert np.array_equal(out.values, _counts(20))
    assert list(out.headers) == [(250 + i) % 256 for i in range(20)]
    assert parser.counters() == {"frames": 20, "dropped": 0, "resyncs": 0, "skipped_bytes": 0,
                                 "seq_gaps": 0}


def test_flipped_bit_is_dropped_and_counted():
    frames = [sp.encode_frame(i, c) for i, c in enumerate(_counts(30))]
    bad = bytearray(frames[10])
    bad[7] ^= 0x10
    frames[10] = bytes(bad)
    parser = sp.StretchFrameParser()
    out = parser.feed(b"".join(frames))
    assert len(out) == 29 and parser.resyncs == 1 and parser.dropped == 1
    assert parser.seq_gaps == 1
    assert np.array_equal(out.values, np.delete(_counts(30), 10, axis=0))


def test_gap_across_wrap_is_counted():
    parser = sp.StretchFrameParser()
    parser.feed(sp.encode_frames(250, _counts(5)))  # 250..254
    parser.feed(sp.encode_frames(2, _counts(3)))  # 255, 0, 1 missing
    assert parser.seq_gaps == 3


_NOISE = st.lists(st.integers(0, 255).filter(lambda x: x != 0xA5), max_size=40).map(bytes)


@settings(max_examples=60, deadline=None)
@given(garbage=st.lists(_NOISE, min_size=21, max_size=21), chunk=st.integers(1, 64))
def test_every_frame_survives_line_noise_between_frames(garbage, chunk):
    # noise without the header's first byte cannot hide a frame or fake one
    good = _counts(20)
    pairs = enumerate(zip(garbage, good, strict=False))
    stream = b"".join(g + sp.encode_frame(i, c) for i, (g, c) in pairs) + garbage[-1]
    parser = sp.StretchFrameParser()
    got = [parser.feed(stream[i:i + chunk]) for i in range(0, len(stream), chunk)]
    values = np.vstack([g.values for g in got if len(g)])
    assert np.array_equal(values, good)
    assert parser.frames == 20 and parser.seq_gaps == 0
    assert parser.resyncs == sum(1 for g in garbage[:20] if g)
    assert parser.dropped >= parser.resyncs
    assert parser.skipped_bytes + parser.pending == sum(len(g) for g in garbage)


@settings(max_examples=40, deadline=None)
@given(data=st.binary(min_size=0, max_size=400))
def test_random_bytes_do_not_crash_and_counters_add_up(data):
    parser = sp.StretchFrameParser()
    parser.feed(data)
    assert parser.skipped_bytes + parser.pending + parser.frames * sp.FRAME_SIZE == len(data)
