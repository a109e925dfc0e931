#!/usr/bin/env python3
"""Seed corpora for the fuzz targets, made from files already in the tree (resources/, tests/data/), the
shared real data when present (--data) and pydicom's test files when pydicom is installed.

Usage: make_seeds.py --out SEED_DIR --source SOURCE_DIR [--data DATA_DIR]
Each target's seeds go to SEED_DIR/<target>/ (beside the hand-written ones copied from corpus/). Every
seed is kept under MAX_SEED bytes so that the campaigns stay fast."""
import argparse
import glob
import os
import shutil
import struct
import zlib

MAX_SEED = 64 * 1024
MAX_SERIES_SEED = 160 * 1024  # three slices of pydicom's CT_small
SEPARATOR = b"\n--trident-fuzz-next-file--\n"  # tests/fuzz/fuzz_support.hpp kFileSeparator


def put(out, target, name, data, limit=MAX_SEED):
    if len(data) > limit:
        return
    os.makedirs(os.path.join(out, target), exist_ok=True)
    with open(os.path.join(out, target, name), "wb") as f:
        f.write(data)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def png(width, height, bit_depth, colour_type, pixel):
    """A PNG of one repeated pixel (bytes per pixel as given)."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + pixel * width for _ in range(height))
    header = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def json_seeds(out, src):
    for target, pattern in [("tool_file", "resources/tools/*.json"), ("site_config", "resources/sites/*.json"),
                            ("camera_calibration_json", "resources/calibration/*.json"),
                            ("fiducial_layout", "resources/fiducials/*.json"),
                            ("plan_file", "resources/implants/*.json"),
                            ("plan_file", "tests/fuzz/corpus/case_file/plan_step.json")]:
        for f in sorted(glob.glob(os.path.join(src, pattern))):
            put(out, target, os.path.basename(f), read(f))
    # The plan step's anatomy on its own, as readAnatomy reads it.
    put(out, "plan_file", "anatomy.json",
        b'{"nerve_canal_mm": [[0, 5, -20], [10, 5, -20]], "nerve_canal_radius_mm": 1.2, '
        b'"teeth": [{"fdi": 45, "crown_mm": [20, 0, 0], "apex_mm": [20, 0, -15], "radius_mm": 3.0}]}')
    for f in sorted(glob.glob(os.path.join(src, "tests/fuzz/corpus/*/*.json"))):
        put(out, "case_file", "step_" + os.path.basename(f), read(f))


def yaml_seeds(out, src):
    """The in-tree rig as OpenCV YAML, in the layout saveOpenCvYaml writes."""
    import json

    def matrix(name, rows, cols, values):
        data = ", ".join(repr(float(v)) for v in values)
        return "%s: !!opencv-matrix\n   rows: %d\n   cols: %d\n   dt: d\n   data: [ %s ]\n" % (name, rows, cols, data)

    for f in sorted(glob.glob(os.path.join(src, "resources/calibration/*.json"))):
        rig = json.loads(read(f))
        text = "%%YAML:1.0\n---\nworld: %s\ncameras:\n" % rig["world"]
        text += "".join("   - %s\n" % c["name"] for c in rig["cameras"])
        for c in rig["cameras"]:
            n = c["name"]
            text += "%s_image_size:\n   - %d\n   - %d\n" % (n, c["image_size"][0], c["image_size"][1])
            text += matrix(n + "_camera_matrix", 3, 3, c["K"]) + matrix(n + "_distortion_coefficients", 1, 5, c["dist"])
            text += matrix(n + "_R", 3, 3, c["R"]) + matrix(n + "_t", 3, 1, c["t"])
        put(out, "camera_calibration_yaml", os.path.basename(f)[:-5] + ".yaml", text.encode())


def plus_seeds(out, src):
    """The PLUS landmark recording cut to its first frames (DimSize patched)."""
    for f in sorted(glob.glob(os.path.join(src, "tests/data/**/*.mha"), recursive=True)):
        lines, frames = [], 6
        for line in read(f).split(b"\n"):
            if line.startswith(b"Seq_Frame"):
                if int(line[9:13]) >= frames:
                    continue
            elif line.startswith(b"DimSize"):
                line = b"DimSize = 0 0 %d" % frames
            lines.append(line)
            if line.startswith(b"ElementDataFile"):
                break
        put(out, "sequence_mha", os.path.basename(f), b"\n".join(lines) + b"\n")


def pose_seeds(out, data):
    files = sorted(glob.glob(os.path.join(data, "ndi-pivot-recording", "*.txt")))
    for f in files[:4]:
        put(out, "pose_text", "ndi_" + os.path.basename(f), read(f))
    rows = [b"r00,r01,r02,tx,r10,r11,r12,ty,r20,r21,r22,tz,p,q,r,s"]
    for f in files[:24]:
        rows.append(b",".join(read(f).split()))
    if files:
        put(out, "pose_csv", "ndi_pivot.csv", b"\n".join(rows) + b"\n")


def image_seeds(out, data):
    put(out, "frame_image", "grey8_640x480.png", png(640, 480, 8, 0, b"\x10"))
    put(out, "frame_image", "grey16_640x480.png", png(640, 480, 16, 0, b"\x01\x00"))
    put(out, "frame_image", "grey8_8x8.png", png(8, 8, 8, 0, b"\xff"))
    put(out, "frame_image", "rgb_4x4.png", png(4, 4, 8, 2, b"\x10\x20\x30"))
    for f in sorted(glob.glob(os.path.join(data, "opencv-chessboard-stereo", "*.jpg")))[:2]:
        put(out, "frame_image", os.path.basename(f), read(f))


def dicom_seeds(out, data):
    try:
        import pydicom
        test_files = os.path.join(os.path.dirname(pydicom.__file__), "data", "test_files")
    except ImportError:
        pydicom = None
        test_files = "/usr/lib/python3/dist-packages/pydicom/data/test_files"
    for f in sorted(glob.glob(os.path.join(test_files, "*.dcm"))):
        put(out, "dicom_file", os.path.basename(f), read(f))
    # The real CT series, when present, is too big for a seed (0.5 MB a slice): it is not used.
    if pydicom is None:
        return
    import io

    def slices(name, count, step, tilt=0.0):
        ds = pydicom.dcmread(os.path.join(test_files, name))
        parts = []
        for i in range(count):
            ds.ImagePositionPatient = [float(ds.ImagePositionPatient[0]), float(ds.ImagePositionPatient[1]) + tilt * i,
                                       float(ds.ImagePositionPatient[2]) + step * i]
            ds.InstanceNumber = i + 1
            ds.SOPInstanceUID = "1.2.826.0.1.3680043.8.498.%d" % (1000 + i)
            buf = io.BytesIO()
            ds.save_as(buf, write_like_original=False)
            parts.append(buf.getvalue())
        return SEPARATOR.join(parts)

    for name, tag in [("CT_small.dcm", "ct"), ("MR_small.dcm", "mr")]:
        if not os.path.exists(os.path.join(test_files, name)):
            continue
        put(out, "dicom_series", tag + "_regular", slices(name, 3, 1.25), MAX_SERIES_SEED)
        put(out, "dicom_series", tag + "_tilted", slices(name, 3, 1.0, tilt=0.4), MAX_SERIES_SEED)
        put(out, "dicom_series", tag + "_duplicate", slices(name, 2, 0.0), MAX_SERIES_SEED)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--out", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--data", default="")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    json_seeds(a.out, a.source)
    plus_seeds(a.out, a.source)
    yaml_seeds(a.out, a.source)
    image_seeds(a.out, a.data)
    dicom_seeds(a.out, a.data)
    if a.data and os.path.isdir(a.data):
        pose_seeds(a.out, a.data)


if __name__ == "__main__":
    main()
