#!/usr/bin/env python3
"""A third-party MSP client, YAMSPy (PyPI `yamspy`), against `aerovdc hil`'s flight controller.

tests/hil.rs (`a_third_party_msp_client_talks_to_the_emulated_flight_controller`) starts
`aerovdc hil` and runs this script on its flight-controller pty:

    .venv-oracle/bin/python tests/oracle/msp_client.py --port /dev/pts/N [--require]

It checks what a client written against real firmware expects:

- `MSPy.connect` completes: every identity command it sends (MSP_API_VERSION, MSP_FC_VARIANT,
  MSP_FC_VERSION, MSP_BUILD_INFO, MSP_BOARD_INFO, MSP_UID, MSP_ACC_TRIM, MSP_NAME, MSP_STATUS,
  MSP_STATUS_EX) gets a reply, and the emulator identifies as Betaflight ("BTFL");
- MSP_ATTITUDE, MSP_RAW_IMU, MSP_ANALOG and MSP_MOTOR decode with YAMSPy's own readers: the
  heading in 0..359 (Betaflight's convention), 1 g on the accelerometer's Z when level, the
  battery voltage from the 9-byte MSP_ANALOG, eight motor outputs;
- MSP_SET_MOTOR with 16 bytes is acknowledged, a short one is refused with '!' (Betaflight's
  MSP_RESULT_ERROR), and so is an unknown command;
- a v2 request is answered in v2.

Prints one JSON line of what it read and exits 0 when every check holds, 1 otherwise, and 0
with "SKIP: ..." when yamspy is not importable (--require makes that exit 2).
"""

from __future__ import annotations

import argparse
import json
import struct
import sys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--port", required=True, help="the flight controller's serial port (pty)")
    ap.add_argument("--require", action="store_true", help="exit 2 when yamspy is missing")
    args = ap.parse_args()
    try:
        from yamspy import MSPy
    except ImportError as e:
        print(f"SKIP: yamspy is not importable ({e}); pip install yamspy")
        return 2 if args.require else 0

    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)

    out = {}
    with MSPy(device=args.port, loglevel="WARNING", logfilename=None) as board:
        if board == 1:
            print("FAIL: MSPy could not connect")
            return 1
        cfg = board.CONFIG
        out["identifier"] = cfg["flightControllerIdentifier"]
        out["api"] = cfg["apiVersion"]
        out["version"] = cfg["flightControllerVersion"]
        out["board"] = cfg["boardIdentifier"]
        out["name"] = cfg["name"]
        check(cfg["flightControllerIdentifier"] == "BTFL", "FC_VARIANT is BTFL")
        check(cfg["apiVersion"] == "1.49.0", "API 1.49")
        check(cfg["boardIdentifier"] == "AVDC", "BOARD_INFO identifier")
        check(cfg["name"] == "aerovdc-hil", "MSP_NAME")

        board.fast_read_attitude()
        roll, pitch, heading = board.SENSOR_DATA["kinematics"]
        out["attitude"] = [roll, pitch, heading]
        check(0 <= heading < 360, f"heading {heading} in 0..359")
        check(abs(roll) < 10 and abs(pitch) < 10, "near level at hover")

        board.fast_read_imu()
        acc = list(board.SENSOR_DATA["accelerometer"])
        out["acc"] = acc
        check(1900 < acc[2] < 2200, f"1 g on Z: {acc}")

        board.fast_read_analog()
        out["vbat"] = board.ANALOG["voltage"]
        check(18.0 < board.ANALOG["voltage"] < 26.0, f"battery {board.ANALOG['voltage']} V")

        def ask(code, data=()):
            board.send_RAW_msg(code, data=list(data))
            handler = board.receive_msg()
            result = board.process_recv_data(handler)
            return handler, result

        h, _ = ask(MSPy.MSPCodes["MSP_MOTOR"])
        out["motors"] = list(board.MOTOR_DATA)
        check(h["code"] == 104 and len(board.MOTOR_DATA) == 8, "MSP_MOTOR: 8 outputs")

        h, r = ask(MSPy.MSPCodes["MSP_SET_MOTOR"], struct.pack("<8H", *[1000] * 8))
        check(h["code"] == 214 and not h["unsupported"] and r == 0, "MSP_SET_MOTOR acknowledged")
        h, _ = ask(MSPy.MSPCodes["MSP_SET_MOTOR"], struct.pack("<H", 1000))
        check(h["unsupported"] == 1, "a short MSP_SET_MOTOR is refused with '!'")
        h, _ = ask(MSPy.MSPCodes["MSP_BOXNAMES"])
        check(h["unsupported"] == 1, "an unknown command gets '!'")

        # MSP_ATTITUDE as a v2 request (YAMSPy sends v2 only for codes above 255).
        frame = bytearray(b"$X<\x00" + struct.pack("<HH", 108, 0))
        crc = 0
        for b in frame[3:]:
            crc = MSPy._crc8_dvb_s2(crc, b)
        frame.append(crc)
        board.conn.write(frame)
        h = board.receive_msg()
        size = h["message_length_expected"]
        # process_recv_data pops what it reads: 0 left is a whole MSP_ATTITUDE consumed.
        r = board.process_recv_data(h)
        out["v2_reply"] = {"version": h["msp_version"], "code": h["code"], "size": size}
        check(
            h["msp_version"] == 2 and h["code"] == 108 and size == 6 and r == 0,
            f"v2 answered in v2: {out['v2_reply']}, process_recv_data {r}",
        )
        # A v2-only command (above 255) unknown to the emulator: '!' in v2.
        h, _ = ask(0x2000 + 0x11)
        check(h["unsupported"] == 1 and h["msp_version"] == 2, "unknown v2 command gets v2 '!'")

    out["failures"] = failures
    print(json.dumps(out))
    if failures:
        print("FAIL: " + "; ".join(failures))
        return 1
    print("OK: YAMSPy talked to the emulated flight controller")
    return 0


if __name__ == "__main__":
    sys.exit(main())
