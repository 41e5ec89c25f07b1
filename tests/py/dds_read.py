"""Reads DDS files with Pillow and writes what it gives. tests/readers.rs runs it.

    python3 dds_read.py SPEC.json OUT_DIR

SPEC.json is a list of files, each with the layout of its levels as the DDS format
lays them out (the caller computes it: headers of 148 bytes, then every level in
order):
    { "path": "...", "name": "b8-rgba-normal",
      "levels": [ { "width": 40, "height": 24, "offset": 148, "bytes": 3840 }, ... ] }

For each file, Image.open and load: level 0 as Pillow's DDS plugin reads it, written
to OUT_DIR/NAME_0.raw (Image.tobytes: the mode's bytes, rows top first). The plugin
reads only level 0; for levels 1 and up the decoder it chose for level 0 (its tile:
the decoder's name and arguments) decodes the level's bytes at the given offset,
through Image.frombytes, to OUT_DIR/NAME_K.raw. A file Pillow refuses is reported
with the exception's type and message, nothing written. Prints one JSON object:
    { "python": sys.executable, "pillow": version,
      "files": [ { "name", "mode", "size", "levels": [raw paths], "decoder",
                   "error": null or "Type: message" } ] }
"""

import json
import os
import sys

import PIL
from PIL import Image


def read(spec, out_dir):
    name = spec["name"]
    result = {"name": name, "mode": None, "size": None, "levels": [], "decoder": None, "error": None}
    try:
        im = Image.open(spec["path"])
        if im.format != "DDS":
            raise ValueError(f"opened as {im.format}, not DDS")
        tile = im.tile[0]
        decoder, args = tile[0], tile[3]
        im.load()
    except Exception as e:  # noqa: BLE001 - every refusal is reported, not raised
        result["error"] = f"{type(e).__name__}: {e}"
        return result
    result["mode"] = im.mode
    result["size"] = list(im.size)
    result["decoder"] = [decoder, list(args) if isinstance(args, tuple) else args]
    with open(spec["path"], "rb") as f:
        data = f.read()
    for k, level in enumerate(spec["levels"]):
        if k == 0:
            pixels = im.tobytes()
        else:
            chunk = data[level["offset"] : level["offset"] + level["bytes"]]
            if len(chunk) != level["bytes"]:
                result["error"] = f"level {k}: the file ends before its {level['bytes']} bytes"
                return result
            size = (level["width"], level["height"])
            pixels = Image.frombytes(im.mode, size, chunk, decoder, args).tobytes()
        path = os.path.join(out_dir, f"{name}_{k}.raw")
        with open(path, "wb") as f:
            f.write(pixels)
        result["levels"].append(path)
    return result


def main():
    with open(sys.argv[1], encoding="utf-8") as f:
        specs = json.load(f)
    out_dir = sys.argv[2]
    files = [read(s, out_dir) for s in specs]
    print(json.dumps({"python": os.path.realpath(sys.executable), "pillow": PIL.__version__, "files": files}))


main()
