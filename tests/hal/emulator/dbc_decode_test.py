#!/usr/bin/python3
"""Reads hal/emulator/edgegrasp-gripper.dbc with canmatrix (a third-party DBC reader; Debian's
python3-canmatrix) and decodes the frames of a real bring-up and grip (dbc_move.frames, which
dbc_test.cpp checks against driver + emulator) into named signals with the expected values.

usage: dbc_decode_test.py DBC FRAMES      exit 0 pass, 1 fail, 77 skip (no canmatrix)
"""
import contextlib
import io
import sys
from decimal import Decimal


def main(dbc_path, frames_path):
    quiet = io.StringIO()  # canmatrix prints "xls is not supported" etc. on import
    try:
        with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
            import canmatrix
            import canmatrix.formats
    except ImportError as e:
        print(f"SKIP: canmatrix not available ({e}); apt-get install python3-canmatrix")
        return 77

    with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
        db = canmatrix.formats.loadp_flat(dbc_path)
    failures = []

    def check(what, got, want):
        if got != want:
            failures.append(f"{what}: got {got!r}, want {want!r}")

    frames = []
    with open(frames_path) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            cob, data = line.split()[0].split("#")
            frames.append((int(cob, 16), bytes.fromhex(data)))
    check("frames in file", len(frames) > 10, True)

    decoded = []  # (message name, {signal: DecodedSignal})
    for cob, data in frames:
        frame = db.frame_by_id(canmatrix.ArbitrationId(cob))
        if frame is None:
            failures.append(f"0x{cob:03X}: no message in the DBC")
            continue
        check(f"{frame.name} length", len(data), frame.size)
        decoded.append((frame.name, frame.decode(data)))

    def values(name, signal, kind="phys_value"):
        return [getattr(d[signal], kind) for n, d in decoded if n == name]

    # NMT: enter pre-operational, then start, both addressed to node 10.
    check("NMT commands", values("NMT", "NmtCommand", "named_value"),
          ["Enter pre-operational", "Start"])
    check("NMT node ids", values("NMT", "NmtNodeId"), [10, 10])
    # Heartbeat: boot-up, then operational.
    check("heartbeat states", values("Heartbeat", "NmtState", "named_value"),
          ["Boot-up", "Operational"])
    # RPDO1: the CiA 402 enable sequence, the two moves, quick stop on the EMCY.
    check("controlwords", values("RPDO1", "Controlword", "named_value"),
          ["Shutdown", "Switch on", "Enable operation", "New set-point, change immediately",
           "Enable operation, change immediately", "New set-point, change immediately",
           "Enable operation, change immediately", "Quick stop"])
    check("targets (mm)", values("RPDO1", "TargetPosition"),
          [Decimal(v) for v in ("10", "10", "10", "60", "60", "0", "0", "30")])
    # TPDO1: state changes with the position in mm.
    sw = values("TPDO1", "Statusword", "raw_value")
    pos = values("TPDO1", "PositionActual")
    check("first statusword", sw[0], 0x0240)
    check("first position (mm)", pos[0], Decimal("10"))
    check("operation enabled + target reached at 60 mm",
          (0x0637, Decimal("60")) in list(zip(sw, pos)), True)
    check("object held (bit 14) at 30 mm", (0x4637, Decimal("30")) in list(zip(sw, pos)), True)
    check("last statusword (fault)", sw[-1] & 0x4F, 0x08)
    # EMCY: the injected over-current with error register bit 0.
    check("EMCY codes", values("EMCY", "EmcyErrorCode", "named_value"), ["Continuous over-current"])
    check("EMCY register", values("EMCY", "EmcyErrorRegister"), [1])
    # Units and signedness as the table says.
    tpdo = db.frame_by_name("TPDO1")
    check("PositionActual unit", tpdo.signal_by_name("PositionActual").unit, "mm")
    check("PositionActual signed", tpdo.signal_by_name("PositionActual").is_signed, True)
    check("negative position decodes signed",
          tpdo.decode(bytes.fromhex("3702F6FFFFFF"))["PositionActual"].phys_value, Decimal("-0.010"))
    check("SYNC", db.frame_by_id(canmatrix.ArbitrationId(0x080)).name, "SYNC")

    for f in failures:
        print("FAIL:", f)
    print(f"{len(decoded)} frames decoded, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
