#!/usr/bin/env python3
"""Decodes a TensorBoard event file independently of the project's C++ reader and compares it with CSV logs.

The records' masked CRC-32C are recomputed here (bit by bit, not with the project's table), the Event
messages are parsed with Debian's python3-protobuf from the project's own .proto (compiled with protoc into a
temporary folder), and every value of every CSV row must be in the file once, at its step, under the tag
<prefix>/<column>, with no scalar the CSVs do not have.

  tensorboard_events_check.py --proto core/tensorboard_event.proto --events FILE \
      --csv eval=run/eval.csv --csv episodes=run/episodes.csv [--images TAG=N] [--ignore TAG]
"""
import argparse
import csv
import decimal
import importlib
import os
import struct
import subprocess
import sys
import tempfile


def crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


def masked(data: bytes) -> int:
    c = crc32c(data)
    return (((c >> 15) | (c << 17)) + 0xA282EAD8) & 0xFFFFFFFF


def records(path):
    with open(path, "rb") as f:
        blob = f.read()
    at, n = 0, 0
    while at < len(blob):
        if len(blob) - at < 12:
            raise SystemExit(f"{path}: record {n}: truncated header")
        header = blob[at:at + 8]
        (length,) = struct.unpack("<Q", header)
        (length_crc,) = struct.unpack("<I", blob[at + 8:at + 12])
        if length_crc != masked(header):
            raise SystemExit(f"{path}: record {n}: length CRC {length_crc:#x} != {masked(header):#x}")
        data = blob[at + 12:at + 12 + length]
        (data_crc,) = struct.unpack("<I", blob[at + 12 + length:at + 16 + length])
        if len(data) != length or data_crc != masked(data):
            raise SystemExit(f"{path}: record {n}: data CRC mismatch or truncated")
        yield data
        at += 16 + length
        n += 1


def event_module(proto):
    out = tempfile.mkdtemp(prefix="tb_proto_")
    folder, name = os.path.split(os.path.abspath(proto))
    subprocess.run(["protoc", f"--python_out={out}", f"-I{folder}", name], check=True)
    sys.path.insert(0, out)
    return importlib.import_module(name[:-len(".proto")] + "_pb2")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--proto", required=True)
    ap.add_argument("--events", required=True)
    ap.add_argument("--csv", action="append", default=[], help="PREFIX=FILE")
    ap.add_argument("--images", action="append", default=[], help="TAG=N: at least N PNG images under TAG")
    ap.add_argument("--ignore", action="append", default=[], help="a tag not to compare (a timing)")
    args = ap.parse_args()
    pb = event_module(args.proto)

    scalars, images, problems = {}, {}, []
    for i, data in enumerate(records(args.events)):
        event = pb.Event()
        event.ParseFromString(data)
        if i == 0:
            if event.WhichOneof("what") != "file_version" or event.file_version != "brain.Event:2":
                problems.append("the first record is not the file version 'brain.Event:2'")
            continue
        for v in event.summary.value:
            kind = v.WhichOneof("value")
            if kind == "simple_value":
                key = (v.tag, event.step)
                if key in scalars:
                    problems.append(f"{v.tag} at step {event.step} twice")
                scalars[key] = v.simple_value
            elif kind == "image":
                png = v.image.encoded_image_string
                width, height = struct.unpack(">II", png[16:24])
                if png[:8] != b"\x89PNG\r\n\x1a\n" or (width, height) != (v.image.width, v.image.height):
                    problems.append(f"{v.tag} at step {event.step}: not a PNG of {v.image.width}x{v.image.height}")
                images[v.tag] = images.get(v.tag, 0) + 1

    compared = set()
    values = 0
    for spec in args.csv:
        prefix, path = spec.split("=", 1)
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        header = rows[0]
        for row in rows[1:]:
            step = int(row[0])
            for column, text in zip(header[1:], row[1:]):
                tag = f"{prefix}/{column}"
                if tag in args.ignore:
                    compared.add((tag, step))
                    continue
                want = float(text)
                got = scalars.get((tag, step))
                compared.add((tag, step))
                values += 1
                # The CSV rounds to its printed digits (half a unit of the last), the event to a float32.
                allowed = 0.5 * 10.0 ** decimal.Decimal(text).as_tuple().exponent + 1e-6 * abs(want)
                if got is None:
                    problems.append(f"{path}: {column} at step {step} is not in the event file")
                elif abs(got - want) > allowed:
                    problems.append(f"{path}: {column} at step {step}: CSV {want}, event {got}")
    extra = sorted(set(scalars) - compared)
    if extra:
        problems.append(f"{len(extra)} scalars no CSV row has, e.g. {extra[:3]}")
    for spec in args.images:
        tag, n = spec.rsplit("=", 1)
        if images.get(tag, 0) < int(n):
            problems.append(f"{images.get(tag, 0)} images under {tag}, expected at least {n}")
    if problems:
        print(f"{args.events}: " + "\n  ".join(problems[:20]), file=sys.stderr)
        return 1
    print(f"{args.events}: {values} values equal to the CSVs', {sum(images.values())} images, CRCs checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
