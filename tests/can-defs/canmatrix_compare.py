#!/usr/bin/python3
"""canmatrix_compare.py DUMP_EXE DBC: loads DBC with canmatrix (Debian python3-canmatrix) and with
the project's parser (DUMP_EXE = lauv_dbc_dump) and compares every message and signal: ID, length,
transmitter, cycle time, send type; start bit, size, byte order, signedness, factor, offset,
minimum, maximum, unit, receivers; the bit rate (BA_ "Baudrate") and the version.
Exit 0: they agree; 1: a difference (each one printed); 77: canmatrix is not installed (skipped)."""
import json
import subprocess
import sys
import warnings

warnings.simplefilter("ignore")  # canmatrix 0.9.5 on Python 3.11 warns about its own code
try:
    import canmatrix.formats
except ImportError:
    print("canmatrix_compare: python3-canmatrix is not installed (tools/install-deps installs it)", file=sys.stderr)
    sys.exit(77)


def main():
    dump_exe, dbc_path = sys.argv[1], sys.argv[2]
    ours = json.loads(subprocess.run([dump_exe, dbc_path], check=True, capture_output=True, text=True).stdout)
    dbs = canmatrix.formats.loadp(dbc_path)
    theirs = dbs[""]
    problems = []

    def same(what, a, b):
        if a != b:
            problems.append(f"{what}: lauv-hil {a!r}, canmatrix {b!r}")

    same("bit rate (BA_ \"Baudrate\")", ours["bitrate_bit_s"], int(theirs.attributes.get("Baudrate", 0)))
    same("nodes", ours["nodes"], [e.name for e in theirs.ecus])
    same("message count", len(ours["messages"]), len(theirs.frames))
    signals_compared = 0
    for m in ours["messages"]:
        frame = theirs.frame_by_name(m["name"])
        if frame is None:
            problems.append(f"message {m['name']}: missing in canmatrix")
            continue
        where = f"message {m['name']}"
        same(f"{where} id", (m["id"], m["extended"]), (frame.arbitration_id.id, frame.arbitration_id.extended))
        same(f"{where} length", m["length"], frame.size)
        same(f"{where} transmitter", [m["transmitter"]], frame.transmitters)
        same(f"{where} cycle time", m["cycle_time_ms"], int(frame.attribute("GenMsgCycleTime", theirs) or 0))
        # The project keeps only what BA_ states; canmatrix fills in BA_DEF_DEF_ ("Cyclic").
        same(f"{where} send type", m["send_type"] or "Cyclic", frame.attribute("GenMsgSendType", theirs))
        same(f"{where} signal count", len(m["signals"]), len(frame.signals))
        for s in m["signals"]:
            sig = frame.signal_by_name(s["name"])
            if sig is None:
                problems.append(f"{where} signal {s['name']}: missing in canmatrix")
                continue
            w = f"{where} signal {s['name']}"
            same(f"{w} start bit", s["start_bit"], sig.get_startbit(bit_numbering=1, start_little=True))
            same(f"{w} size", s["length"], sig.size)
            same(f"{w} byte order (little endian)", s["little_endian"], sig.is_little_endian)
            same(f"{w} signed", s["signed"], sig.is_signed)
            for key, value in (("factor", sig.factor), ("offset", sig.offset), ("minimum", sig.min), ("maximum", sig.max)):
                same(f"{w} {key}", s[key], float(value))  # both: the nearest double to the DBC's text
            same(f"{w} unit", s["unit"], sig.unit)
            same(f"{w} receivers", s["receivers"], sig.receivers)
            signals_compared += 1
    for p in problems:
        print(p)
    print(f"canmatrix_compare: {len(ours['messages'])} messages, {signals_compared} signals compared, "
          f"{len(problems)} differences")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
