#!/usr/bin/python3
"""Generates the tiny YOLO-layout ONNX models of tests/executor/onnx_detector_test.cpp.

Run with Debian's python3 (python3-onnx):  /usr/bin/python3 tests/data/yolo/make_models.py

Every model takes a 1x3x64x64 input and has 16 "anchors", one per 16x16 input patch (anchor
i = row * 4 + col). Its output is a constant table plus one input-dependent channel: the "tv"
class score of anchor i is 0.5 x the mean red value of patch i (a 16x16 stride-16 convolution), so
a test can light one anchor by painting its patch red (the letterbox's grey padding gives the
anchors of the top and bottom rows a tv score of 0.11). Classes (classes.txt): chair, bed, tv.

  yolo_v8.onnx   [1, 7, 16]  (cx, cy, w, h, chair, bed, tv) x anchors
  yolo_v5.onnx   [1, 16, 8]  anchors x (cx, cy, w, h, objectness, chair, bed, tv)
  bad_shape.onnx [1, 6, 16]  fits neither layout for 3 classes

Constant boxes, in input pixels (tests expect these through the letterbox):
  anchor 0  (16, 16, 16, 16)  chair 0.9           v5: obj 0.9, chair 1.0
  anchor 1  (18, 16, 16, 16)  chair 0.8 (NMS)     v5: obj 0.8, chair 1.0
  anchor 2  (18, 16, 16, 16)  bed 0.7             v5: obj 1.0, bed 0.7
  anchor 3  (48, 48, 8, 8)    bed 0.2 (dropped)   v5: obj 0.2, bed 1.0
  others    their patch (16 col + 8, 16 row + 8, 16, 16), scores 0 (v5: obj 1.0)
"""
import os

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

HERE = os.path.dirname(os.path.abspath(__file__))
CLASSES = ["chair", "bed", "tv"]
N = 16


def table(v5):
    c = len(CLASSES)
    k = (5 if v5 else 4) + c
    first = 5 if v5 else 4
    t = np.zeros((k, N), dtype=np.float32)
    for i in range(N):
        row, col = divmod(i, 4)
        t[0:4, i] = [16 * col + 8, 16 * row + 8, 16, 16]
        if v5:
            t[4, i] = 1.0
    rows = {0: ((16, 16, 16, 16), 0, 0.9, 1.0), 1: ((18, 16, 16, 16), 0, 0.8, 1.0),
            2: ((18, 16, 16, 16), 1, 1.0, 0.7), 3: ((48, 48, 8, 8), 1, 0.2, 1.0)}
    for i, (box, cls, obj, score) in rows.items():
        t[0:4, i] = box
        if v5:
            t[4, i] = obj
            t[first + cls, i] = score
        else:
            t[first + cls, i] = obj if i < 2 else (0.7 if i == 2 else 0.2)
    return t


def model(channels, const, transpose, name):
    w = np.zeros((channels, 3, 16, 16), dtype=np.float32)
    if channels >= 7:
        w[channels - 1, 0, :, :] = 0.5 / 256.0  # Last channel (tv): 0.5 x mean red of the patch.
    nodes = [
        helper.make_node("Conv", ["images", "W"], ["conv"], strides=[16, 16], kernel_shape=[16, 16]),
        helper.make_node("Reshape", ["conv", "shape"], ["flat"]),
    ]
    last = "flat"
    if transpose:
        nodes.append(helper.make_node("Transpose", ["flat"], ["flat_t"], perm=[0, 2, 1]))
        last = "flat_t"
    nodes.append(helper.make_node("Add", [last, "table"], ["output0"]))
    out_shape = [1, N, channels] if transpose else [1, channels, N]
    graph = helper.make_graph(
        nodes, name,
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 64, 64])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, out_shape)],
        initializer=[numpy_helper.from_array(w, "W"),
                     numpy_helper.from_array(np.array([1, channels, N], dtype=np.int64), "shape"),
                     numpy_helper.from_array(const.reshape(out_shape).astype(np.float32), "table")])
    m = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    m.ir_version = 7
    onnx.checker.check_model(m)
    onnx.save(m, os.path.join(HERE, name + ".onnx"))


def main():
    model(7, table(False), False, "yolo_v8")
    model(8, table(True).T.copy(), True, "yolo_v5")
    model(6, np.zeros((6, N), dtype=np.float32), False, "bad_shape")
    with open(os.path.join(HERE, "classes.txt"), "w") as f:
        f.write("\n".join(CLASSES) + "\n")


if __name__ == "__main__":
    main()
