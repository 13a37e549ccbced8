"""Record parser: clean streams, every corruption kind, arbitrary bytes (hypothesis)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspsim.glove.protocol import (
    RecordParser,
    encode_record,
    encode_records,
    rate_from_period,
    sample_period_command,
)


def _values(k, n=22, seed=0):
    return np.random.default_rng(seed).integers(1, 255, (k, n))


def test_clean_stream_in_one_feed_and_byte_by_byte():
    v = _values(50)
    data = encode_records(v)
    whole = RecordParser(22).feed(data)
    assert np.array_equal(whole.values, v)
    parser = RecordParser(22)
    got = [parser.feed(data[i:i + 1]).values for i in range(len(data))]
    assert np.array_equal(np.vstack(got), v)
    assert parser.counters() == {"frames": 50, "dropped": 0, "resyncs": 0, "skipped_bytes": 0}


def test_status_byte_and_18_sensors():
    v = _values(5, 18)
    data = encode_records(v, b"G", status=np.array([1, 3, 5, 7, 1]))
    parsed = RecordParser(18, status=True).feed(data)
    assert np.array_equal(parsed.values, v)
    assert parsed.status.tolist() == [1, 3, 5, 7, 1]
    assert bytes(parsed.headers) == b"GGGGG"


def test_each_corruption_kind_is_dropped_and_the_next_record_read():
    v = _values(6)
    recs = [encode_record(row) for row in v]
    zero_inside = bytearray(recs[1])
    zero_inside[7] = 0
    short = recs[2][:9] + b"\x00"
    wrong_header = b"x" + recs[3][1:]
    data = recs[0] + bytes(zero_inside) + short + wrong_header + recs[4] + recs[5]
    parser = RecordParser(22)
    parsed = parser.feed(data)
    assert np.array_equal(parsed.values, v[[0, 4, 5]])
    assert parser.resyncs == 1 and parser.dropped == 3
    assert parser.skipped_bytes == len(data) - 3 * 24


def test_garbage_prefix_as_when_connecting_mid_stream():
    v = _values(3)
    data = encode_record(v[0])[7:] + encode_records(v[1:])
    parser = RecordParser(22)
    assert np.array_equal(parser.feed(data).values, v[1:])
    assert parser.resyncs == 1


def test_rate_command_round_trip():
    assert sample_period_command(100) == b"t 1152 1\r"
    assert abs(rate_from_period(2560, 1) - 45) < 0.1
    assert rate_from_period(1152, 0) == 0.0


@settings(max_examples=300, deadline=None)
@given(garbage=st.binary(max_size=200), cut=st.integers(0, 300), n=st.sampled_from([18, 22]),
       status=st.booleans())
def test_arbitrary_bytes_never_crash_and_next_valid_record_is_read(garbage, cut, n, status):
    v = _values(3, n, seed=len(garbage))
    tail = encode_records(v, status=np.ones(3, np.uint8) if status else None)
    parser = RecordParser(n, status=status)
    data = garbage + b"\x00" + tail  # a terminator ends whatever the garbage was
    cut = min(cut, len(data))
    out = [parser.feed(data[:cut]), parser.feed(data[cut:])]
    values = np.vstack([o.values for o in out])
    # the three records after the garbage are read (garbage may add records of its own)
    assert values.shape[0] >= 3 and np.array_equal(values[-3:], v)
    assert np.all(values != 0)
    assert parser.frames == values.shape[0]


@settings(max_examples=200, deadline=None)
@given(data=st.binary(max_size=500), chunk=st.integers(1, 64))
def test_pure_garbage_in_any_chunking(data, chunk):
    parser = RecordParser(22)
    total = sum(len(parser.feed(data[i:i + chunk])) for i in range(0, len(data), chunk))
    assert total == parser.frames
    assert parser.pending < parser.size
