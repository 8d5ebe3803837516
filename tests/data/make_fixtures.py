#!/usr/bin/env python3
"""Regenerates the loader fixtures in tests/data (python3 standard library only).

    python3 tests/data/make_fixtures.py

tiny10.pgm     10x10 map_server image: black border, 254 interior, a few probe pixels.
tiny10*.yaml   map_server YAML variants over tiny10.pgm (trinary, negate, scale, raw, depot-style).
two_rooms.png  60x30 RGB plan: grey (128) outside, black walls, two white rooms joined by a door.
three_rooms.dxf  a 9 x 5 m flat in millimetres: three rooms, doors, a window, labels, furniture.
"""
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write_png(path, width, height, rows, channels=3):
    """rows: list of bytes objects, width*channels each."""
    colour_type = {1: 0, 3: 2, 4: 6}[channels]
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(tag, data):
        body = tag + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9))
    png += chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def tiny_pgm():
    w = h = 10
    px = [[254] * w for _ in range(h)]
    for i in range(w):
        px[0][i] = px[h - 1][i] = 0
        px[i][0] = px[i][w - 1] = 0
    px[2][2] = 205  # p = 0.19608: unknown with free_thresh 0.196, free with 0.25
    px[2][3] = 100  # p = 0.608: unknown (trinary), graded (scale)
    px[2][4] = 89   # p = 0.651: occupied
    px[2][5] = 205
    with open(os.path.join(HERE, "tiny10.pgm"), "wb") as f:
        f.write(b"P5\n# reasonnavi test fixture\n10 10\n255\n")
        f.write(bytes(v for row in px for v in row))
    yamls = {
        "tiny10.yaml": "image: tiny10.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\n"
                       "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        "tiny10_negate.yaml": "image: tiny10.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"
                              "negate: true\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        "tiny10_scale.yaml": "image: ./tiny10.pgm\nmode: scale\nresolution: 0.5\n"
                             "origin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                             "free_thresh: 0.196\n",
        "tiny10_raw.yaml": "image: tiny10.pgm\nmode: raw\nresolution: 0.5\norigin: [0, 0, 0]\n"
                           "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        "tiny10_depot_thresh.yaml": "image: tiny10.pgm\nmode: trinary\nresolution: 0.5\n"
                                    "origin: [0.0, 0.0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                                    "free_thresh: 0.25\n",
    }
    for name, text in yamls.items():
        with open(os.path.join(HERE, name), "w") as f:
            f.write(text)


def two_rooms_png():
    w, h = 60, 30
    grey, black, white = (128, 128, 128), (0, 0, 0), (255, 255, 255)
    img = [[grey] * w for _ in range(h)]
    # Building: rows 3..26, cols 3..56; walls 2 px thick.
    for r in range(3, 27):
        for c in range(3, 57):
            wall = r < 5 or r > 24 or c < 5 or c > 54 or (29 <= c <= 30 and not 12 <= r <= 17)
            img[r][c] = black if wall else white
    rows = [bytes(v for p in row for v in p) for row in img]
    write_png(os.path.join(HERE, "two_rooms.png"), w, h, rows)


# ---------------------------------------------------------------- DXF (AC1015, ASCII)
class Dxf:
    def __init__(self, insunits):
        self.insunits = insunits
        self.layers = ["0"]
        self.blocks = []  # (name, base, entity text)
        self.entities = []

    def layer(self, name):
        if name not in self.layers:
            self.layers.append(name)
        return name

    @staticmethod
    def _line(layer, a, b):
        return f"0\nLINE\n8\n{layer}\n10\n{a[0]}\n20\n{a[1]}\n30\n0\n11\n{b[0]}\n21\n{b[1]}\n31\n0\n"

    @staticmethod
    def _lwpoly(layer, pts, closed, bulges=None):
        s = f"0\nLWPOLYLINE\n100\nAcDbEntity\n8\n{layer}\n100\nAcDbPolyline\n90\n{len(pts)}\n70\n{1 if closed else 0}\n"
        for i, p in enumerate(pts):
            s += f"10\n{p[0]}\n20\n{p[1]}\n"
            if bulges and bulges[i]:
                s += f"42\n{bulges[i]}\n"
        return s

    @staticmethod
    def _arc(layer, c, r, a0, a1):
        return f"0\nARC\n8\n{layer}\n10\n{c[0]}\n20\n{c[1]}\n30\n0\n40\n{r}\n50\n{a0}\n51\n{a1}\n"

    @staticmethod
    def _circle(layer, c, r):
        return f"0\nCIRCLE\n8\n{layer}\n10\n{c[0]}\n20\n{c[1]}\n30\n0\n40\n{r}\n"

    @staticmethod
    def _ellipse(layer, c, major, ratio):
        return (f"0\nELLIPSE\n100\nAcDbEntity\n8\n{layer}\n100\nAcDbEllipse\n10\n{c[0]}\n20\n{c[1]}\n30\n0\n"
                f"11\n{major[0]}\n21\n{major[1]}\n31\n0\n40\n{ratio}\n41\n0\n42\n{2 * math.pi}\n")

    @staticmethod
    def _text(layer, p, height, text):
        return f"0\nTEXT\n8\n{layer}\n10\n{p[0]}\n20\n{p[1]}\n30\n0\n40\n{height}\n1\n{text}\n"

    @staticmethod
    def _mtext(layer, p, height, text, attach=5):
        return (f"0\nMTEXT\n100\nAcDbEntity\n8\n{layer}\n100\nAcDbMText\n10\n{p[0]}\n20\n{p[1]}\n30\n0\n"
                f"40\n{height}\n71\n{attach}\n1\n{text}\n")

    @staticmethod
    def _insert(layer, name, p, sx=1, sy=1, angle=0, cols=1, rows=1, csp=0, rsp=0):
        s = f"0\nINSERT\n8\n{layer}\n2\n{name}\n10\n{p[0]}\n20\n{p[1]}\n30\n0\n41\n{sx}\n42\n{sy}\n50\n{angle}\n"
        if cols > 1 or rows > 1:
            s += f"70\n{cols}\n71\n{rows}\n44\n{csp}\n45\n{rsp}\n"
        return s

    def add(self, kind, layer, *args, **kw):
        self.layer(layer)
        self.entities.append(getattr(self, "_" + kind)(layer, *args, **kw))

    def block(self, name, base, items):
        """items: list of (kind, layer, args...)."""
        body = ""
        for kind, layer, *args in items:
            self.layer(layer)
            body += getattr(self, "_" + kind)(layer, *args)
        self.blocks.append((name, base, body))

    def write(self, path):
        out = "0\nSECTION\n2\nHEADER\n9\n$ACADVER\n1\nAC1015\n9\n$INSUNITS\n70\n" + str(self.insunits) + "\n0\nENDSEC\n"
        out += "0\nSECTION\n2\nTABLES\n0\nTABLE\n2\nLAYER\n70\n" + str(len(self.layers)) + "\n"
        for name in self.layers:
            out += f"0\nLAYER\n2\n{name}\n70\n0\n62\n7\n6\nCONTINUOUS\n"
        out += "0\nENDTAB\n0\nENDSEC\n0\nSECTION\n2\nBLOCKS\n"
        for name, base, body in self.blocks:
            out += f"0\nBLOCK\n8\n0\n2\n{name}\n70\n0\n10\n{base[0]}\n20\n{base[1]}\n30\n0\n3\n{name}\n{body}0\nENDBLK\n8\n0\n"
        out += "0\nENDSEC\n0\nSECTION\n2\nENTITIES\n" + "".join(self.entities) + "0\nENDSEC\n0\nEOF\n"
        with open(path, "w") as f:
            f.write(out)


def rect(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def three_rooms_dxf():
    """9000 x 5000 mm flat: rooms A (0-4000), B (4000-9000, y 0-2500), C (4000-9000, y 2500-5000).
    Outer walls 150 mm as two closed LWPOLYLINEs (outline and inner line); inner walls as LINE pairs
    with door gaps of 900 mm closed by swing arcs on the door layer; a window gap on the window
    layer (room A's left wall); labels as TEXT and MTEXT; a bed block inserted rotated, with a nested pillow block."""
    d = Dxf(insunits=4)
    W, H, t = 9000, 5000, 150
    wall = "A-WALL"
    # Outer wall with a window opening in the left wall (y 1000..2000), closed by the window.
    d.add("lwpoly", wall, [(-t, 2000), (-t, H + t), (W + t, H + t), (W + t, -t), (-t, -t),
                           (-t, 1000)], False)
    d.add("lwpoly", wall, [(0, 2000), (0, H), (W, H), (W, 0), (0, 0), (0, 1000)], False)
    d.add("line", wall, (-t, 1000), (0, 1000))
    d.add("line", wall, (-t, 2000), (0, 2000))
    # Wall between A and B/C at x = 4000..4100, door gap y 1000..1900 (into B), 3500..4400 (into C).
    for x in (4000, 4100):
        d.add("line", wall, (x, 0), (x, 1000))
        d.add("line", wall, (x, 1900), (x, 3500))
        d.add("line", wall, (x, 4400), (x, H))
    for y in (1000, 1900, 3500, 4400):
        d.add("line", wall, (4000, y), (4100, y))
    # Wall between B and C at y = 2500..2600, x 4100..9000, no door (B and C connect through A).
    d.add("line", wall, (4100, 2500), (W, 2500))
    d.add("line", wall, (4100, 2600), (W, 2600))
    # Door swings (layer A-DOOR): leaf + 90 degree arc in each gap.
    door = "A-DOOR"
    d.add("line", door, (4100, 1000), (5000, 1000))
    d.add("arc", door, (4100, 1000), 900, 0, 90)
    d.add("line", door, (4100, 3500), (5000, 3500))
    d.add("arc", door, (4100, 3500), 900, 0, 90)
    # The window in room A's outer wall (layer A-GLAZ): two panes across the opening.
    d.add("line", "A-GLAZ", (-100, 1000), (-100, 2000))
    d.add("line", "A-GLAZ", (-50, 1000), (-50, 2000))
    # Labels.
    d.add("text", "A-ANNO-TEXT", (1500, 2500), 250, "LIVING")
    d.add("mtext", "A-ANNO-TEXT", (6500, 1250), 250, r"{\fArial|b1;\C1;BED}\PROOM")
    d.add("text", "A-ANNO-TEXT", (6000, 3700), 250, "KITCHEN")
    # Furniture: a bulged table outline, a circle, an ellipse, a bed block with a nested pillow.
    furn = "A-FURN"
    d.add("lwpoly", furn, [(800, 800), (1800, 800), (1800, 1400), (800, 1400)], True,
          bulges=[0, 0.4, 0, 0.4])
    d.add("circle", furn, (2800, 4000), 300)
    d.add("ellipse", furn, (7500, 4200), (400, 0), 0.5)
    d.block("PILLOW", (0, 0), [("lwpoly", "0", rect(0, 0, 600, 300), True)])
    d.block("BED", (1000, 0), [("lwpoly", "0", rect(0, 0, 2000, 1400), True),
                               ("insert", "0", "PILLOW", (1300, 100)),
                               ("insert", "0", "PILLOW", (1300, 1000))])
    d.add("insert", furn, "BED", (8800, 1200), 1, 1, 90)
    d.write(os.path.join(HERE, "three_rooms.dxf"))


if __name__ == "__main__":
    tiny_pgm()
    two_rooms_png()
    three_rooms_dxf()
