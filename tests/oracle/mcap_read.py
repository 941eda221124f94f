#!/usr/bin/env python3
"""An independent reader of `log.mcap` (docs/logs.md): the `mcap` package from PyPI reads every
channel of a `sim --log both` run and checks it against the run's `log.csv`: one message per
CSV row on each of the 9 channels, log times round(t*1e9) and sequences `cycle`, every JSON
value equal to its CSV cell (bit for bit: both are shortest round-trip decimal forms), every
CSV column on exactly one topic, and one frame transform per URDF link on /tf.

    python tests/oracle/mcap_read.py --bin target/release/aerovdc [--require]

Without the `mcap` package it prints SKIP and exits 0, or exits 1 with --require.
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

TOPICS = ["/command", "/error", "/failsafe", "/internals", "/reference", "/sensors", "/state",
          "/tf", "/time"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--robot", default="thesis_sim_octo_arm2")
    ap.add_argument("--require", action="store_true")
    a = ap.parse_args()
    try:
        from mcap.reader import make_reader
    except ImportError:
        print("SKIP: the mcap package is not installed")
        return 1 if a.require else 0

    out = tempfile.mkdtemp()
    subprocess.run([a.bin, "sim", "--robot", a.robot, "--log", "both", "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "log.csv")) as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    col = {name: k for k, name in enumerate(header)}
    links = open(os.path.join("robots", a.robot + ".urdf")).read().count("<link ")

    by_topic = {}
    with open(os.path.join(out, "log.mcap"), "rb") as f:
        reader = make_reader(f)
        about = {m.name: m.metadata for m in reader.iter_metadata()}["aerovdc"]
        f.seek(0)
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            assert channel.message_encoding == "json", channel
            by_topic.setdefault(channel.topic, []).append(message)
    assert sorted(by_topic) == TOPICS, sorted(by_topic)
    seen = [0] * len(header)
    for topic, msgs in by_topic.items():
        assert len(msgs) == len(rows), (topic, len(msgs), len(rows))
        for k, m in enumerate(msgs):
            row = rows[k]
            assert m.sequence == int(row[col["cycle"]]), (topic, k)
            assert m.log_time == round(float(row[col["t"]]) * 1e9), (topic, k, m.log_time)
            body = json.loads(m.data)
            if topic == "/tf":
                tf = body["transforms"]
                assert len(tf) == links, (len(tf), links)
                assert tf[0]["parent_frame_id"] == "world"
                for axis in "xyz":
                    assert math.isclose(tf[0]["translation"][axis], float(row[col[axis]]),
                                        rel_tol=1e-12, abs_tol=1e-12)
                continue
            for name, v in body.items():
                c = col[name]
                seen[c] += 1
                x = float(row[c])
                if v is None:
                    assert not math.isfinite(x), (topic, name, k, row[c])
                else:
                    assert v == x, (topic, name, k, v, row[c])
    assert all(n == len(rows) for n in seen), [header[c] for c, n in enumerate(seen)
                                               if n != len(rows)]
    shutil.rmtree(out, ignore_errors=True)
    total = sum(len(m) for m in by_topic.values())
    print(f"mcap (PyPI) read {total} messages on {len(by_topic)} channels, {len(rows)} rows, "
          f"schema {about['schema_version']}: every value equals log.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
