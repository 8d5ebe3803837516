#!/usr/bin/env python3
"""Generates the sample apartment as apartment.dxf and apartment.png (python3 stdlib only).

    python3 samples/apartment/make_apartment.py [output_dir]

One plan model (walls, windows, doors, furniture, labels; metres, x east, y north) is written
twice: as a DXF in millimetres ($INSUNITS = 4) with layers A-WALL, A-GLAZ, A-DOOR, A-FURN and
A-ANNO-ROOM, furniture as blocks (BED, SOFA, TOILET, CHAIR) inserted with rotations, and as an
RGB PNG at 0.02 m/px whose lower-left corner is (-0.7, -0.7) m: mid-grey (128) outside, black
walls, dark blue windows, light door swings, furniture and labels. Both load into the same six
rooms: bedroom, bathroom (labelled BATH), study, hallway, living room, kitchen (about 10 x 8 m inside).
The output is deterministic. Licence: GPL-3.0-or-later (part of reasonnavi).
"""
import math
import os
import struct
import sys
import zlib

# ------------------------------------------------------------------ the plan model (metres)
EXT, INT = 0.2, 0.1  # wall thickness


def split(x0, y0, x1, y1, gaps):
    """A wall rectangle minus gaps along its long axis: list of rectangles."""
    horizontal = (x1 - x0) >= (y1 - y0)
    lo, hi = (x0, x1) if horizontal else (y0, y1)
    out, start = [], lo
    for g0, g1 in sorted(gaps):
        if g0 > start:
            out.append((start, g0))
        start = g1
    if start < hi:
        out.append((start, hi))
    return [(a, y0, b, y1) if horizontal else (x0, a, x1, b) for a, b in out]


WINDOWS_BOTTOM = [(1.0, 3.0), (7.0, 8.5)]
WINDOWS_TOP = [(1.0, 2.6), (4.8, 5.8), (7.5, 9.0)]
ENTRANCE = (4.75, 5.65)
WALLS = (
    split(-EXT, -EXT, 10 + EXT, 0, WINDOWS_BOTTOM)
    + split(-EXT, 8, 10 + EXT, 8 + EXT, WINDOWS_TOP)
    + [(-EXT, 0, 0, 8)]
    + split(10, 0, 10 + EXT, 8, [ENTRANCE])
    + split(0, 5.8, 10, 5.9, [(1.5, 2.4), (4.6, 5.4), (7.5, 8.4)])
    + split(0, 4.5, 10, 4.6, [(2.0, 2.9), (7.0, 7.9)])
    + [(4.0, 5.9, 4.1, 8), (6.5, 5.9, 6.6, 8)]
    + split(5.5, 0, 5.6, 4.5, [(1.0, 1.9)])
)
WINDOWS = [(a, -EXT, b, 0) for a, b in WINDOWS_BOTTOM] + [(a, 8, b, 8 + EXT) for a, b in WINDOWS_TOP]
# Doors: hinge, width, closed leaf direction, open leaf direction (degrees).
DOORS = [
    ((1.5, 5.9), 0.9, 0, 90),     # bedroom
    ((5.4, 5.9), 0.8, 180, 90),   # bathroom
    ((8.4, 5.9), 0.9, 180, 90),   # study
    ((2.0, 4.5), 0.9, 0, 270),    # living room
    ((7.9, 4.5), 0.9, 180, 270),  # kitchen
    ((5.6, 1.0), 0.9, 90, 0),     # living room <-> kitchen
    ((10.0, 5.65), 0.9, 270, 180),  # entrance
]
# Furniture: ("rect", x0, y0, x1, y1) | ("circle", cx, cy, r) | ("block", name, x, y, angle).
FURNITURE = [
    ("block", "BED", 0.05, 6.1, 0),
    ("rect", 3.4, 6.2, 3.95, 7.9),        # wardrobe
    ("rect", 4.15, 6.3, 4.9, 7.95),       # bath tub
    ("block", "TOILET", 6.1, 7.95, 0),
    ("circle", 5.7, 7.75, 0.18),          # wash basin
    ("rect", 8.0, 7.3, 9.6, 7.95),        # desk
    ("circle", 8.8, 6.9, 0.25),           # desk chair
    ("rect", 9.65, 6.0, 9.95, 7.5),       # bookshelf
    ("block", "SOFA", 0.1, 3.2, -90),
    ("rect", 1.5, 1.6, 2.3, 2.6),         # coffee table
    ("rect", 4.9, 1.2, 5.4, 3.0),         # TV cabinet
    ("rect", 9.4, 0.05, 9.95, 4.4),       # kitchen counter (right)
    ("rect", 6.2, 0.05, 9.4, 0.65),       # kitchen counter (bottom)
    ("circle", 7.4, 2.6, 0.55),           # dining table
    ("block", "CHAIR", 7.4, 3.45, 0),
    ("block", "CHAIR", 7.4, 1.75, 180),
    ("block", "CHAIR", 6.55, 2.6, 90),
    ("block", "CHAIR", 8.25, 2.6, 270),
]
# Block bodies in block coordinates (base point (0, 0)).
BLOCKS = {
    "BED": [("rect", 0, 0, 2.0, 1.6), ("rect", 0.1, 0.15, 0.5, 0.75), ("rect", 0.1, 0.85, 0.5, 1.45)],
    "SOFA": [("rect", 0, 0, 2.2, 0.9), ("rect", 0, 0, 2.2, 0.25), ("rect", 0, 0, 0.2, 0.9),
             ("rect", 2.0, 0, 2.2, 0.9)],
    "TOILET": [("rect", -0.2, -0.2, 0.2, 0), ("ellipse", 0, -0.45, 0.18, 0.25)],
    "CHAIR": [("rect", -0.2, -0.2, 0.2, 0.2), ("rect", -0.2, 0.14, 0.2, 0.2)],
}
LABELS = [  # text, centre, height [m]; LIVING ROOM is an MTEXT with formatting codes.
    ("BEDROOM", (2.8, 7.0), 0.22),
    ("BATH", (5.6, 7.0), 0.22),
    ("STUDY", (7.5, 7.0), 0.22),
    ("HALLWAY", (5.0, 5.2), 0.22),
    ("LIVING ROOM", (3.1, 3.4), 0.22),
    ("KITCHEN", (7.6, 3.95), 0.22),
]

# ------------------------------------------------------------------ DXF (millimetres)
MM = 1000.0


def _num(v):
    return f"{v * MM:.1f}"


def dxf_rect(layer, x0, y0, x1, y1):
    s = f"0\nLWPOLYLINE\n100\nAcDbEntity\n8\n{layer}\n100\nAcDbPolyline\n90\n4\n70\n1\n"
    for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
        s += f"10\n{_num(x)}\n20\n{_num(y)}\n"
    return s


def dxf_line(layer, a, b):
    return f"0\nLINE\n8\n{layer}\n10\n{_num(a[0])}\n20\n{_num(a[1])}\n30\n0\n11\n{_num(b[0])}\n21\n{_num(b[1])}\n31\n0\n"


def dxf_arc(layer, c, r, a0, a1):
    return f"0\nARC\n8\n{layer}\n10\n{_num(c[0])}\n20\n{_num(c[1])}\n30\n0\n40\n{_num(r)}\n50\n{a0}\n51\n{a1}\n"


def dxf_circle(layer, c, r):
    return f"0\nCIRCLE\n8\n{layer}\n10\n{_num(c[0])}\n20\n{_num(c[1])}\n30\n0\n40\n{_num(r)}\n"


def dxf_ellipse(layer, c, rx, ry):
    return (f"0\nELLIPSE\n100\nAcDbEntity\n8\n{layer}\n100\nAcDbEllipse\n10\n{_num(c[0])}\n20\n{_num(c[1])}\n30\n0\n"
            f"11\n{_num(0)}\n21\n{_num(ry)}\n31\n0\n40\n{rx / ry}\n41\n0\n42\n{2 * math.pi}\n")


def door_arc(door):
    (hx, hy), w, closed, opened = door
    a0, a1 = (closed, opened) if (opened - closed) % 360 == 90 else (opened, closed)
    return (hx, hy), w, a0 % 360, a1 % 360, opened


def write_dxf(path):
    layers = ["0", "A-WALL", "A-GLAZ", "A-DOOR", "A-FURN", "A-ANNO-ROOM"]
    ents = ""
    for x0, y0, x1, y1 in WALLS:
        ents += dxf_rect("A-WALL", x0, y0, x1, y1)
    for x0, y0, x1, y1 in WINDOWS:  # Two panes across the opening, and the jambs.
        for f in (1 / 3, 2 / 3):
            y = y0 + (y1 - y0) * f
            ents += dxf_line("A-GLAZ", (x0, y), (x1, y))
        ents += dxf_line("A-GLAZ", (x0, y0), (x0, y1)) + dxf_line("A-GLAZ", (x1, y0), (x1, y1))
    for door in DOORS:
        c, w, a0, a1, opened = door_arc(door)
        ents += dxf_arc("A-DOOR", c, w, a0, a1)
        rad = math.radians(opened)
        ents += dxf_line("A-DOOR", c, (c[0] + w * math.cos(rad), c[1] + w * math.sin(rad)))
    for item in FURNITURE:
        if item[0] == "rect":
            ents += dxf_rect("A-FURN", *item[1:])
        elif item[0] == "circle":
            ents += dxf_circle("A-FURN", (item[1], item[2]), item[3])
        else:
            _, name, x, y, angle = item
            ents += (f"0\nINSERT\n8\nA-FURN\n2\n{name}\n10\n{_num(x)}\n20\n{_num(y)}\n30\n0\n"
                     f"41\n1\n42\n1\n50\n{angle}\n")
    for text, (cx, cy), h in LABELS:
        if text == "LIVING ROOM":
            ents += (f"0\nMTEXT\n100\nAcDbEntity\n8\nA-ANNO-ROOM\n100\nAcDbMText\n10\n{_num(cx)}\n20\n{_num(cy)}\n"
                     f"30\n0\n40\n{_num(h)}\n71\n5\n1\n{{\\fArial|b1;LIVING}}\\~ROOM\n")
        else:  # TEXT with middle-centre justification (72 = 1, 73 = 2) at the centre.
            ents += (f"0\nTEXT\n8\nA-ANNO-ROOM\n10\n{_num(cx)}\n20\n{_num(cy)}\n30\n0\n40\n{_num(h)}\n"
                     f"1\n{text}\n72\n1\n11\n{_num(cx)}\n21\n{_num(cy)}\n31\n0\n73\n2\n")
    blocks = ""
    for name, body in BLOCKS.items():
        blocks += f"0\nBLOCK\n8\n0\n2\n{name}\n70\n0\n10\n0\n20\n0\n30\n0\n3\n{name}\n"
        for b in body:
            if b[0] == "rect":
                blocks += dxf_rect("0", *b[1:])
            else:
                blocks += dxf_ellipse("0", (b[1], b[2]), b[3], b[4])
        blocks += "0\nENDBLK\n8\n0\n"
    out = ("999\nreasonnavi sample apartment (GPL-3.0-or-later), generated by make_apartment.py\n"
           "0\nSECTION\n2\nHEADER\n9\n$ACADVER\n1\nAC1015\n9\n$INSUNITS\n70\n4\n0\nENDSEC\n"
           "0\nSECTION\n2\nTABLES\n0\nTABLE\n2\nLAYER\n70\n" + str(len(layers)) + "\n")
    colours = {"0": 7, "A-WALL": 7, "A-GLAZ": 5, "A-DOOR": 30, "A-FURN": 8, "A-ANNO-ROOM": 3}
    for name in layers:
        out += f"0\nLAYER\n2\n{name}\n70\n0\n62\n{colours[name]}\n6\nCONTINUOUS\n"
    out += "0\nENDTAB\n0\nENDSEC\n0\nSECTION\n2\nBLOCKS\n" + blocks + "0\nENDSEC\n"
    out += "0\nSECTION\n2\nENTITIES\n" + ents + "0\nENDSEC\n0\nEOF\n"
    with open(path, "w", newline="\n") as f:
        f.write(out)


# ------------------------------------------------------------------ PNG (0.02 m/px)
RES = 0.02
X0, Y0, X1, Y1 = -0.7, -0.7, 10.7, 8.7
W, H = round((X1 - X0) / RES), round((Y1 - Y0) / RES)
OUTSIDE, WHITE, BLACK = (128, 128, 128), (255, 255, 255), (0, 0, 0)
WINDOW, DOOR, FURN, TEXT = (30, 60, 140), (210, 160, 110), (165, 165, 165), (100, 140, 245)

FONT = {  # 5x7 glyphs, rows top to bottom.
    "A": ["01110", "10001", "10001", "11111", "10001", "10001", "10001"],
    "B": ["11110", "10001", "10001", "11110", "10001", "10001", "11110"],
    "C": ["01110", "10001", "10000", "10000", "10000", "10001", "01110"],
    "D": ["11110", "10001", "10001", "10001", "10001", "10001", "11110"],
    "E": ["11111", "10000", "10000", "11110", "10000", "10000", "11111"],
    "G": ["01110", "10001", "10000", "10111", "10001", "10001", "01111"],
    "H": ["10001", "10001", "10001", "11111", "10001", "10001", "10001"],
    "I": ["01110", "00100", "00100", "00100", "00100", "00100", "01110"],
    "K": ["10001", "10010", "10100", "11000", "10100", "10010", "10001"],
    "L": ["10000", "10000", "10000", "10000", "10000", "10000", "11111"],
    "M": ["10001", "11011", "10101", "10101", "10001", "10001", "10001"],
    "N": ["10001", "11001", "10101", "10011", "10001", "10001", "10001"],
    "O": ["01110", "10001", "10001", "10001", "10001", "10001", "01110"],
    "R": ["11110", "10001", "10001", "11110", "10100", "10010", "10001"],
    "S": ["01111", "10000", "10000", "01110", "00001", "00001", "11110"],
    "T": ["11111", "00100", "00100", "00100", "00100", "00100", "00100"],
    "U": ["10001", "10001", "10001", "10001", "10001", "10001", "01110"],
    "V": ["10001", "10001", "10001", "10001", "10001", "01010", "00100"],
    "W": ["10001", "10001", "10001", "10101", "10101", "10101", "01010"],
    "Y": ["10001", "10001", "01010", "00100", "00100", "00100", "00100"],
    " ": ["00000"] * 7,
}


class Canvas:
    def __init__(self):
        self.px = [[WHITE] * W for _ in range(H)]

    @staticmethod
    def to_px(x, y):  # world -> continuous (u, v)
        return (x - X0) / RES, (Y1 - y) / RES

    def set(self, c, r, colour):
        if 0 <= r < H and 0 <= c < W:
            self.px[r][c] = colour

    def fill_rect(self, x0, y0, x1, y1, colour):
        """Pixels whose centre lies inside [x0, x1] x [y0, y1]."""
        for r in range(H):
            y = Y1 - (r + 0.5) * RES
            if not y0 <= y <= y1:
                continue
            for c in range(W):
                x = X0 + (c + 0.5) * RES
                if x0 <= x <= x1:
                    self.px[r][c] = colour

    def line(self, a, b, colour):
        (u0, v0), (u1, v1) = self.to_px(*a), self.to_px(*b)
        n = max(1, int(max(abs(u1 - u0), abs(v1 - v0)) * 2))
        for i in range(n + 1):
            t = i / n
            self.set(int(u0 + (u1 - u0) * t), int(v0 + (v1 - v0) * t), colour)

    def polyline(self, pts, colour, closed=True):
        for i in range(len(pts) - (0 if closed else 1)):
            self.line(pts[i], pts[(i + 1) % len(pts)], colour)

    def text(self, s, cx, cy, scale, colour):
        u, v = self.to_px(cx, cy)
        width = len(s) * 6 * scale - scale
        left, top = int(round(u - width / 2)), int(round(v - 7 * scale / 2))
        for k, ch in enumerate(s):
            for gy, row in enumerate(FONT[ch]):
                for gx, bit in enumerate(row):
                    if bit == "1":
                        for dy in range(scale):
                            for dx in range(scale):
                                self.set(left + k * 6 * scale + gx * scale + dx, top + gy * scale + dy, colour)


def rect_pts(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def transform(pts, x, y, angle):
    a = math.radians(angle)
    return [(x + px * math.cos(a) - py * math.sin(a), y + px * math.sin(a) + py * math.cos(a)) for px, py in pts]


def ellipse_pts(cx, cy, rx, ry, n=36):
    return [(cx + rx * math.cos(2 * math.pi * i / n), cy + ry * math.sin(2 * math.pi * i / n)) for i in range(n)]


def write_png(path):
    cv = Canvas()
    # Outside the building's outer wall line: mid-grey (read as unknown).
    for r in range(H):
        y = Y1 - (r + 0.5) * RES
        for c in range(W):
            x = X0 + (c + 0.5) * RES
            if not (-EXT <= x <= 10 + EXT and -EXT <= y <= 8 + EXT):
                cv.px[r][c] = OUTSIDE
    # The entrance opening stays open to the outside grey (as in the DXF).
    for item in FURNITURE:
        if item[0] == "rect":
            cv.polyline(rect_pts(*item[1:]), FURN)
        elif item[0] == "circle":
            cv.polyline(ellipse_pts(item[1], item[2], item[3], item[3]), FURN)
        else:
            _, name, x, y, angle = item
            for b in BLOCKS[name]:
                pts = rect_pts(*b[1:]) if b[0] == "rect" else ellipse_pts(b[1], b[2], b[3], b[4])
                cv.polyline(transform(pts, x, y, angle), FURN)
    for door in DOORS:
        c, w, a0, a1, opened = door_arc(door)
        span = (a1 - a0) % 360
        arc = [(c[0] + w * math.cos(math.radians(a0 + span * i / 30)),
                c[1] + w * math.sin(math.radians(a0 + span * i / 30))) for i in range(31)]
        cv.polyline(arc, DOOR, closed=False)
        rad = math.radians(opened)
        cv.line(c, (c[0] + w * math.cos(rad), c[1] + w * math.sin(rad)), DOOR)
    for text, (x, y), _ in LABELS:
        cv.text(text, x, y, 2, TEXT)
    for rect in WINDOWS:
        cv.fill_rect(*rect, WINDOW)
    for rect in WALLS:
        cv.fill_rect(*rect, BLACK)
    raw = b"".join(b"\x00" + bytes(v for p in row for v in p) for row in cv.px)

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(png)


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    write_dxf(os.path.join(out, "apartment.dxf"))
    write_png(os.path.join(out, "apartment.png"))
