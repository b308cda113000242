#!/usr/bin/env python3
"""Checks a screenshot of urbanvoro-gui the way a person would look at it:
right size, background where nothing is, and the expected patch colours (or
none of a colour that must be hidden). Standard library only (zlib PNG decode).

  check_png.py IMG.png --size 640x480 --palette render/palette.h \
      --patch 0:2000 --patch 1:100 --no-patch 2 --background-fraction 0.2:0.9
"""
import argparse
import re
import struct
import sys
import zlib


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG file")
    pos, idat, width, height, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                sys.exit(f"{path}: expected 8-bit RGB(A), got depth {depth} type {ctype}")
        elif kind == b"IDAT":
            idat += body
    bpp = 4 if ctype == 6 else 3
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ftype == 1:
                line[i] = (line[i] + a) & 255
            elif ftype == 2:
                line[i] = (line[i] + b) & 255
            elif ftype == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(width)])
        prev = line
    return width, height, rows


def read_palette(header):
    text = open(header).read()
    block = text[text.index("kPatchPalette"):]
    block = block[:block.index("}};")]
    pal = [tuple(int(v) for v in m) for m in re.findall(r"\{\{(\d+), (\d+), (\d+), \d+\}\}", block)]
    cblock = text[text.index("kConditionPalette"):]
    cblock = cblock[:cblock.index("}};")]
    cond = [tuple(int(v) for v in m)
            for m in re.findall(r"\{\{(\d+), (\d+), (\d+), \d+\}\}", cblock)]
    bg = re.search(r"kBackground = \{\{(\d+), (\d+), (\d+)", text)
    extra = {name: tuple(int(v) for v in re.search(name + r" = \{\{(\d+), (\d+), (\d+)", text).groups())
             for name in ("kUncovered", "kSeedInside", "kSeedOutside", "kCorner")
             if re.search(name + r" = \{\{", text)}
    for i, c in enumerate(cond):
        extra[f"condition{i}"] = c
    # The sequential colour map (sequential_colour's stops), sampled finely.
    sblock = text[text.index("stops = {"):]
    stops = [tuple(float(v) for v in m)
             for m in re.findall(r"\{(\d+), (\d+), (\d+)\}", sblock[:sblock.index("}};")])]
    ramp = []
    for i in range(33):
        x = i / 32 * (len(stops) - 1)
        j = min(int(x), len(stops) - 2)
        f = x - j
        ramp.append(tuple(round(stops[j][k] + f * (stops[j + 1][k] - stops[j][k])) for k in range(3)))
    extra["ramp"] = ramp
    return pal, tuple(int(v) for v in bg.groups()), extra


def shade_of(p, c, tol=14):
    """p is colour c under the view's lighting (c scaled by 0.25..1.05).
    Dark pixels (wireframe lines, deep shade) are ambiguous and never match."""
    if max(p) < 70:
        return False
    cc = sum(v * v for v in c)
    k = sum(a * b for a, b in zip(p, c)) / cc
    return 0.25 <= k <= 1.05 and max(abs(a - k * b) for a, b in zip(p, c)) <= tol


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("png")
    ap.add_argument("--size", required=True)
    ap.add_argument("--palette", required=True)
    ap.add_argument("--patch", action="append", default=[], help="INDEX:MIN_PIXELS")
    ap.add_argument("--no-patch", action="append", default=[], type=int)
    ap.add_argument("--colour", action="append", default=[], help="NAME:MIN_PIXELS (kUncovered, kSeedInside, conditionI for kConditionPalette[I], ...)")
    ap.add_argument("--ramp", type=int, default=0,
                    help="MIN_PIXELS in the colours of the sequential map (quantities, slices)")
    ap.add_argument("--differs-from", action="append", default=[],
                    help="OTHER.png:MIN_PIXELS: at least that many pixels differ from OTHER")
    ap.add_argument("--background-fraction", default="0.05:0.95")
    ap.add_argument("--ui", action="store_true",
                    help="panels cover the corners and the left 380 px: the view is right of them")
    a = ap.parse_args()
    width, height, rows = read_png(a.png)
    want_w, want_h = (int(v) for v in a.size.split("x"))
    failures = []
    if (width, height) != (want_w, want_h):
        sys.exit(f"{a.png}: size {width}x{height}, expected {want_w}x{want_h}")
    pal, bg, extra = read_palette(a.palette)
    pixels = [p for row in rows for p in row]
    n_bg = sum(1 for p in pixels if p == bg)
    frac = n_bg / len(pixels)
    lo, hi = (float(v) for v in a.background_fraction.split(":"))
    if not lo <= frac <= hi:
        failures.append(f"background covers {frac:.2f} of the image, expected {lo}..{hi}")
    for x, y in () if a.ui else ((0, 0), (width - 1, 0), (0, height - 1), (width - 1, height - 1)):
        if rows[y][x] != bg:
            failures.append(f"corner ({x},{y}) is {rows[y][x]}, expected background {bg}")
    view_left = 380 if a.ui else 0  # kPanelWidth + 20 at scale 1 (app/gui/panels.h)
    centre = rows[height // 2][(view_left + width) // 2]
    if centre == bg:
        failures.append("the image centre shows background: the scene is not framed")

    def count(c):
        return sum(1 for p in pixels if p != bg and shade_of(p, c))

    report = [f"{a.png}: {width}x{height}, background {frac:.2f}"]
    for spec in a.patch:
        i, need = (int(v) for v in spec.split(":"))
        n = count(pal[i % len(pal)])
        report.append(f"patch {i} {pal[i % len(pal)]}: {n} px (need >= {need})")
        if n < need:
            failures.append(f"patch {i} colour {pal[i % len(pal)]}: {n} pixels, expected >= {need}")
    for i in a.no_patch:
        n = count(pal[i % len(pal)])
        report.append(f"patch {i} {pal[i % len(pal)]}: {n} px (must be hidden)")
        if n > 0:
            failures.append(f"patch {i} colour {pal[i % len(pal)]}: {n} pixels, expected none")
    for spec in a.colour:
        name, need = spec.split(":")
        n = count(extra[name])
        report.append(f"{name} {extra[name]}: {n} px (need >= {need})")
        if n < int(need):
            failures.append(f"{name} {extra[name]}: {n} pixels, expected >= {need}")
    if a.ramp:
        ramp = extra["ramp"]
        n = sum(1 for p in pixels if p != bg and any(shade_of(p, c, tol=10) for c in ramp))
        report.append(f"sequential map: {n} px (need >= {a.ramp})")
        if n < a.ramp:
            failures.append(f"sequential map colours: {n} pixels, expected >= {a.ramp}")
    for spec in a.differs_from:
        other, need = spec.rsplit(":", 1)
        ow, oh, orows = read_png(other)
        if (ow, oh) != (width, height):
            failures.append(f"{other} is {ow}x{oh}, cannot compare")
            continue
        n = sum(1 for r1, r2 in zip(rows, orows) for p, q in zip(r1, r2) if p != q)
        report.append(f"differs from {other}: {n} px (need >= {need})")
        if n < int(need):
            failures.append(f"only {n} pixels differ from {other}, expected >= {need}")
    print("\n".join(report))
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
