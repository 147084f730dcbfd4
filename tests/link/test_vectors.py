"""pc_bridge.protocol against the shared vectors the C tests also check (tests/vectors/)."""
import math
from pathlib import Path

import pytest

from pc_bridge import protocol as p

VECTORS = Path(__file__).resolve().parent.parent / "vectors"


def rows(name):
    for line in (VECTORS / name).read_text().splitlines():
        if line and not line.startswith("#"):
            yield line.split()


def unhex(s):
    return b"" if s == "-" else bytes.fromhex(s)


def test_crc_check_value_of_the_catalogue():
    assert p.crc16(b"123456789") == 0x29B1


@pytest.mark.parametrize("data,crc", list(rows("crc16.txt")))
def test_crc_vectors(data, crc):
    assert p.crc16(unhex(data)) == int(crc, 16)


@pytest.mark.parametrize("ftype,seq,payload,wire", list(rows("frames.txt")))
def test_frame_vectors(ftype, seq, payload, wire):
    out = p.encode(int(ftype, 16), int(seq), unhex(payload))
    assert out.hex() == wire
    assert len(out) == p.wire_size(len(unhex(payload)))


@pytest.mark.parametrize("stream,events,text", list(rows("decode.txt")))
def test_decode_vectors(stream, events, text):
    d = p.Decoder()
    got = []
    data = unhex(stream)
    for b in data:
        r = d.push(b)
        if isinstance(r, p.Frame):
            got.append(f"ok:{r.type:02x}:{r.seq}:{r.payload.hex() or '-'}")
        elif r is not None:
            got.append(r)
    assert (",".join(got) or "-") == events
    frames, console = p.Decoder().feed(data)
    assert console == unhex(text)
    assert len(frames) == events.count("ok:")


def test_message_vectors():
    found = {r[0]: r for r in rows("messages.txt")}
    ref = found["ref"]
    v = [float(x) for x in ref[1:14]]
    knot = p.Knot(v[0], tuple(v[1:4]), tuple(v[4:7]), tuple(v[7:10]), tuple(v[10:13]))
    assert knot.pack().hex() == ref[14]
    assert p.Knot.unpack(bytes.fromhex(ref[14])) == knot
    tel = p.Telemetry.unpack(bytes.fromhex(found["telemetry"][22]))
    assert tel.t_us == int(found["telemetry"][1]) and tel.duty[1] == 10000 and tel.ref_gaps == 3
    assert tel.pack().hex() == found["telemetry"][22]
    flow = p.Flow.unpack(bytes.fromhex(found["flow"][8]))
    assert [flow.free_slots, flow.next_seq, flow.frame_errors, flow.underruns] == [64, 65535, 4, 5]


def test_a_knot_with_a_nan_is_refused_before_it_is_sent():
    with pytest.raises(ValueError, match="non-finite"):
        p.Knot(0.0, (math.nan, 0.0, 0.0)).pack()


def test_oversize_payload_is_refused():
    with pytest.raises(ValueError, match="exceeds 64"):
        p.encode(p.REF, 0, bytes(65))


def test_vectors_are_what_the_generator_writes(tmp_path, monkeypatch):
    """The checked-in files are current (regenerate with tests/vectors/generate.py)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("gen", VECTORS / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    monkeypatch.setattr(gen, "HERE", tmp_path)
    gen.main()
    for f in ("crc16.txt", "frames.txt", "decode.txt", "messages.txt"):
        assert (tmp_path / f).read_text() == (VECTORS / f).read_text(), f
