#!/usr/bin/python3
"""Trains a tiny detector of the simulator's rendered objects and exports it to ONNX (issue 15).

  nice build/bench/reasonnavi_detector_frames --out /tmp/frames --houses 24 --frames 60
  /usr/bin/python3 scripts/train_detector.py --frames /tmp/frames --out samples/models/sim_detector

Needs Debian's python3 with torch (CPU), numpy, cv2 and onnx. Not run in CI.

Model: an 8-layer CNN on a 160x160 letterboxed RGB input (the same letterbox as
executor::OnnxDetector: scale to fit, centre, pad grey 114, /255): four 3x3 convolutions to
stride 8 (20x20 cells, `--width` channels), three dilated ones (dilation 2, 4, 8) added back as
context, and a 1x1 head per cell: box (cx, cy, w, h) decoded in the graph
(cx = (col + 0.5 + 2 (2 sigmoid(t) - 1)) * 8, w = (5 sigmoid(t))^2 * 8) and C sigmoid class
scores, no objectness. The ONNX output is the YOLOv8 layout [1, 4 + C, 400] in input pixels.
Targets (centre sampling): a box owns the cells whose centres lie inside it within `--radius`
cells of its centre, and the cell holding its centre; the smaller box wins a shared cell.
Loss, divided by the number of positive cells: sigmoid focal loss (`--gamma`, `--alpha`) over
all cells and classes, the class logits starting at a 0.01 prior, plus `--box-weight` x
(1 - GIoU) on positive cells. The last `--holdout` houses (of the last --frames folder) are not
trained on: the script reports their per-class recall and precision at IoU 0.5 and score
`--score`. `--limit 20 --eval-train` is the overfit check (training-set recall near 1).

Writes OUT/model.onnx, OUT/classes.txt and OUT/report.json (figures, settings, data size).
"""
import argparse
import json
import os
import time

import cv2
import numpy as np
import onnx
import torch
import torch.nn as nn
import torch.nn.functional as F

STRIDE = 8


def letterbox(img, size, pad=114):
    h, w = img.shape[:2]
    r = min(size / w, size / h)
    nw, nh = max(1, min(size, round(w * r))), max(1, min(size, round(h * r)))
    left, top = (size - nw) // 2, (size - nh) // 2
    out = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_LINEAR)
    out = cv2.copyMakeBorder(out, top, size - nh - top, left, size - nw - left,
                             cv2.BORDER_CONSTANT, value=(pad, pad, pad))
    return out, r, left, top


def load(frames_dirs, size, frames_per_house, holdout_houses):
    """The frames of every folder in order; the last `holdout_houses` houses are held out."""
    classes, images, boxes = None, [], []
    for frames_dir in frames_dirs:
        names = [c.strip() for c in open(os.path.join(frames_dir, "classes.txt")) if c.strip()]
        if classes is not None and names != classes:
            raise SystemExit(f"{frames_dir}/classes.txt differs from {frames_dirs[0]}/classes.txt")
        classes = names
        for line in open(os.path.join(frames_dir, "labels.jsonl")):
            row = json.loads(line)
            bgr = cv2.imread(os.path.join(frames_dir, row["image"]))
            if bgr is None:
                raise SystemExit(f"{frames_dir}: cannot read {row['image']}")
            rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
            lb, r, left, top = letterbox(rgb, size)
            images.append(lb)
            b = [[x0 * r + left, y0 * r + top, x1 * r + left, y1 * r + top, k]
                 for x0, y0, x1, y1, k, _ in row["boxes"]]
            boxes.append(np.array(b, dtype=np.float32).reshape(-1, 5))
    split = len(images) - holdout_houses * frames_per_house
    return classes, np.stack(images), boxes, split


def conv(cin, cout, stride=1):
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout),
                         nn.ReLU(inplace=True))


def dilated(c, d):
    return nn.Sequential(nn.Conv2d(c, c, 3, 1, d, dilation=d, bias=False), nn.BatchNorm2d(c),
                         nn.ReLU(inplace=True))


REACH = 2.0  # A cell's box centre lies within +-REACH cells of the cell's centre.
PRIOR = 0.01  # Initial class score: the head's bias starts at logit(PRIOR).


class TinyDetector(nn.Module):
    def __init__(self, classes, size, width=64):
        super().__init__()
        self.c = classes
        w = width
        self.stem = nn.Sequential(conv(3, w // 4, 2), conv(w // 4, w // 2, 2), conv(w // 2, 3 * w // 4, 2),
                                  conv(3 * w // 4, w))
        self.context = nn.Sequential(dilated(w, 2), dilated(w, 4), dilated(w, 8))
        self.head = nn.Conv2d(w, 4 + classes, 1)
        with torch.no_grad():  # Rare positives: start every class score at PRIOR, not 0.5.
            self.head.bias[4:] = float(np.log(PRIOR / (1 - PRIOR)))
        # Decoding as full-shape constants (out = sigmoid * m1 + sigmoid^2 * m2 + offset): OpenCV
        # 4.6 mis-runs Gather and broadcast Adds, but element-wise ops on equal shapes are safe.
        g = size // STRIDE
        k = 4 + classes
        ys, xs = torch.meshgrid(torch.arange(g).float(), torch.arange(g).float(), indexing="ij")
        m1 = torch.zeros(1, k, g, g)
        m2 = torch.zeros(1, k, g, g)
        off = torch.zeros(1, k, g, g)
        m1[:, 0:2] = 2 * REACH * STRIDE           # cx = (col + 0.5 + REACH (2 s - 1)) * stride
        off[:, 0] = (xs + 0.5 - REACH) * STRIDE
        off[:, 1] = (ys + 0.5 - REACH) * STRIDE
        m2[:, 2:4] = 25 * STRIDE                  # w = (5 s)^2 * stride
        m1[:, 4:] = 1                             # class scores: sigmoid
        self.register_buffer("m1", m1)
        self.register_buffer("m2", m2)
        self.register_buffer("off", off)

    def raw(self, x):  # [B, 4 + C, g, g] logits
        f = self.stem(x)
        f = f + self.context(f)
        return self.head(f)

    def decode(self, raw):  # [B, 4 + C, g, g]: boxes in input pixels, class scores
        s = torch.sigmoid(raw)
        return s * self.m1 + (s * s) * self.m2 + self.off

    def forward(self, x):  # The exported graph: [B, 4 + C, N], boxes in input pixels.
        out = self.decode(self.raw(x))
        return out.reshape(1, 4 + self.c, -1)


def targets(boxes, classes, size, radius):
    """Per image: class one-hot [C, N], box targets [4, N] (x0 y0 x1 y1), positive mask [N].

    Centre sampling: a box owns the cells whose centres lie inside it and within `radius` cells
    (< REACH, so that the decode can reach the box centre) of its centre in x and in y, and
    always the cell holding its centre. A cell two boxes want goes to the smaller box."""
    g = size // STRIDE
    n = g * g
    cls = np.zeros((len(boxes), classes, n), np.float32)
    box = np.zeros((len(boxes), 4, n), np.float32)
    pos = np.zeros((len(boxes), n), bool)
    centres = (np.arange(g) + 0.5) * STRIDE
    for i, b in enumerate(boxes):
        order = np.argsort(-(b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])) if len(b) else []
        for j in order:  # Large first, so that small boxes keep their cells.
            x0, y0, x1, y1, k = b[j]
            if x1 - x0 < 2 or y1 - y0 < 2:
                continue
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            cols = (np.abs(centres - cx) <= radius * STRIDE) & (centres > x0) & (centres < x1)
            rows = (np.abs(centres - cy) <= radius * STRIDE) & (centres > y0) & (centres < y1)
            cols[min(g - 1, int(cx / STRIDE))] = True
            rows[min(g - 1, int(cy / STRIDE))] = True
            for r in np.nonzero(rows)[0]:
                for c in np.nonzero(cols)[0]:
                    a = r * g + c
                    cls[i, :, a] = 0
                    cls[i, int(k), a] = 1
                    box[i, :, a] = [x0, y0, x1, y1]
                    pos[i, a] = True
    return torch.from_numpy(cls), torch.from_numpy(box), torch.from_numpy(pos)


def focal(logits, target, gamma, alpha):
    """Sigmoid focal loss (Lin et al. 2017), summed: easy negatives weigh almost nothing."""
    p = torch.sigmoid(logits)
    ce = F.binary_cross_entropy_with_logits(logits, target, reduction="none")
    pt = p * target + (1 - p) * (1 - target)
    w = alpha * target + (1 - alpha) * (1 - target)
    return (w * (1 - pt) ** gamma * ce).sum()


def giou(pred_cxcywh, target_xyxy):
    px0 = pred_cxcywh[:, 0] - pred_cxcywh[:, 2] / 2
    py0 = pred_cxcywh[:, 1] - pred_cxcywh[:, 3] / 2
    px1 = pred_cxcywh[:, 0] + pred_cxcywh[:, 2] / 2
    py1 = pred_cxcywh[:, 1] + pred_cxcywh[:, 3] / 2
    tx0, ty0, tx1, ty1 = target_xyxy.unbind(1)
    iw = (torch.min(px1, tx1) - torch.max(px0, tx0)).clamp(min=0)
    ih = (torch.min(py1, ty1) - torch.max(py0, ty0)).clamp(min=0)
    inter = iw * ih
    union = (px1 - px0) * (py1 - py0) + (tx1 - tx0) * (ty1 - ty0) - inter + 1e-6
    cw = torch.max(px1, tx1) - torch.min(px0, tx0)
    ch = torch.max(py1, ty1) - torch.min(py0, ty0)
    hull = cw * ch + 1e-6
    return inter / union - (hull - union) / hull


def batch_tensor(images):
    return torch.from_numpy(images).permute(0, 3, 1, 2).float() / 255.0


def train(model, images, boxes, args):
    cls_t, box_t, pos_t = targets(boxes, model.c, args.input, args.radius)
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=1e-4)
    steps = args.epochs * ((len(images) + args.batch - 1) // args.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=args.lr, total_steps=steps)
    rng = np.random.default_rng(args.seed)
    for epoch in range(args.epochs):
        order = rng.permutation(len(images))
        total = 0.0
        model.train()
        for s in range(0, len(order), args.batch):
            idx = order[s:s + args.batch]
            x = batch_tensor(images[idx])
            ct, bt, pt = cls_t[idx], box_t[idx].clone(), pos_t[idx]
            if rng.random() < 0.5:  # Horizontal flip: image, cells and boxes.
                g = args.input // STRIDE
                x = torch.flip(x, [3])
                flip = lambda t: torch.flip(t.reshape(*t.shape[:-1], g, g), [-1]).reshape(t.shape)
                ct, bt, pt = flip(ct), flip(bt), flip(pt)
                bt = torch.stack([args.input - bt[:, 2], bt[:, 1], args.input - bt[:, 0], bt[:, 3]], 1)
            raw = model.raw(x)
            box = model.decode(raw)[:, :4].flatten(2)
            logits = raw[:, 4:].flatten(2)
            loss_cls = focal(logits, ct, args.gamma, args.alpha)
            npos = max(1, int(pt.sum()))
            pb = box.permute(0, 2, 1)[pt]
            tb = bt.permute(0, 2, 1)[pt]
            loss_box = (1 - giou(pb, tb)).sum() if len(pb) else torch.zeros(())
            loss = (loss_cls + args.box_weight * loss_box) / npos
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss) * len(idx)
        print(f"epoch {epoch + 1}/{args.epochs} loss {total / len(images):.3f}", flush=True)


def nms_detections(out, score_thr, iou_thr):
    """out [4 + C, N] numpy -> list of (x0, y0, x1, y1, k, score) after per-class NMS (cv2)."""
    box, scores = out[:4], out[4:]
    k = scores.argmax(0)
    s = scores.max(0)
    keep = s >= score_thr
    dets = []
    for c in np.unique(k[keep]):
        m = keep & (k == c)
        rects = [[float(b[0] - b[2] / 2), float(b[1] - b[3] / 2), float(b[2]), float(b[3])]
                 for b in box[:, m].T]
        idx = cv2.dnn.NMSBoxes(rects, s[m].astype(float).tolist(), score_thr, iou_thr)
        for i in np.array(idx).reshape(-1):
            x, y, w, h = rects[i]
            dets.append((x, y, x + w, y + h, int(c), float(s[m][i])))
    return dets


def iou(a, b):
    iw = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    ih = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = iw * ih
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter + 1e-9)


LARGE = 24  # Boxes whose shorter side is >= LARGE input pixels (96 frame pixels) are "large".


def evaluate(model, images, boxes, classes, score, min_side=8):
    """Per-class recall / precision at IoU 0.5 (score >= `score`, class-wise NMS at IoU 0.45),
    on ground-truth boxes with both sides >= min_side input pixels; a detection that matches a
    smaller ground-truth box is neither a true nor a false positive. Also the recall on large
    boxes (shorter side >= LARGE)."""
    model.eval()
    tp = np.zeros(len(classes)); fn = np.zeros(len(classes)); fp = np.zeros(len(classes))
    large = np.zeros(2)  # found, total
    with torch.no_grad():
        outs = np.concatenate([model.decode(model.raw(batch_tensor(images[i:i + 64]))).flatten(2).numpy()
                               for i in range(0, len(images), 64)])
    for out, all_gt in zip(outs, boxes):
        dets = nms_detections(out, score, 0.45)
        gt = [g for g in all_gt if g[2] - g[0] >= min_side and g[3] - g[1] >= min_side]
        small = [g for g in all_gt if not (g[2] - g[0] >= min_side and g[3] - g[1] >= min_side)]
        used = set()
        for g in gt:
            best = max(((iou(d, g), i) for i, d in enumerate(dets) if d[4] == int(g[4]) and i not in used),
                       default=(0, -1))
            hit = best[0] >= 0.5
            if hit:
                tp[int(g[4])] += 1
                used.add(best[1])
            else:
                fn[int(g[4])] += 1
            if min(g[2] - g[0], g[3] - g[1]) >= LARGE:
                large += [hit, 1]
        for i, d in enumerate(dets):
            if i in used or any(d[4] == int(g[4]) and iou(d, g) >= 0.5 for g in small):
                continue
            fp[d[4]] += 1
    per = {c: {"recall": round(float(tp[i] / max(1, tp[i] + fn[i])), 3),
               "precision": round(float(tp[i] / max(1, tp[i] + fp[i])), 3),
               "boxes": int(tp[i] + fn[i])} for i, c in enumerate(classes)}
    total = {"recall": round(float(tp.sum() / max(1, tp.sum() + fn.sum())), 3),
             "precision": round(float(tp.sum() / max(1, tp.sum() + fp.sum())), 3),
             "boxes": int(tp.sum() + fn.sum()),
             "large_box_recall": round(float(large[0] / max(1, large[1])), 3),
             "large_boxes": int(large[1]), "score_threshold": score, "iou": 0.5}
    return per, total


def print_figures(title, per, total):
    print(title, json.dumps(total))
    for c, v in per.items():
        print(f"  {c:14s} recall {v['recall']:.2f} precision {v['precision']:.2f} ({v['boxes']} boxes)")


def strip_constant_identities(path):
    """torch emits Identity nodes on shared constants (the cell grid); OpenCV 4.6 cannot parse an
    Identity of an initializer, so such nodes become initializers themselves."""
    m = onnx.load(path)
    inits = {i.name: i for i in m.graph.initializer}
    for node in list(m.graph.node):
        if node.op_type == "Identity" and node.input[0] in inits:
            copy = onnx.TensorProto()
            copy.CopyFrom(inits[node.input[0]])
            copy.name = node.output[0]
            m.graph.initializer.append(copy)
            m.graph.node.remove(node)
    onnx.save(m, path)


def export(model, path, size, images):
    model.eval()
    dummy = torch.zeros(1, 3, size, size)
    torch.onnx.export(model, dummy, path, opset_version=12, input_names=["images"],
                      output_names=["output0"])
    strip_constant_identities(path)
    # The exported graph must give what torch gives, through OpenCV's DNN module.
    net = cv2.dnn.readNetFromONNX(path)
    x = batch_tensor(images[:1])
    net.setInput(x.numpy())
    got = net.forward()
    with torch.no_grad():
        want = model(x).numpy()
    err = float(np.abs(got - want).max())
    print(f"onnx vs torch max abs diff {err:.2e}, output {list(got.shape)}")
    if err > 1e-2:
        raise SystemExit(f"{path}: OpenCV's output differs from torch's by {err}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", required=True, nargs="+",
                    help="reasonnavi_detector_frames output folders (the last one's last houses are held out)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--input", type=int, default=160)
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=3e-3)
    ap.add_argument("--frames-per-house", type=int, default=60)
    ap.add_argument("--holdout", type=int, default=3, help="houses held out for the figures (the last ones)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--width", type=int, default=64, help="channels of the last layers")
    ap.add_argument("--radius", type=float, default=1.5, help="centre-sampling radius [cells]")
    ap.add_argument("--gamma", type=float, default=2.0, help="focal loss exponent")
    ap.add_argument("--alpha", type=float, default=0.25, help="focal loss positive weight")
    ap.add_argument("--box-weight", type=float, default=2.0, help="weight of the GIoU loss")
    ap.add_argument("--score", type=float, default=0.25, help="score threshold of the figures")
    ap.add_argument("--limit", type=int, default=0,
                    help="train on the first N training frames only (the overfit check)")
    ap.add_argument("--eval-train", action="store_true", help="also report the training set")
    args = ap.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    t0 = time.time()
    classes, images, boxes, split = load(args.frames, args.input, args.frames_per_house, args.holdout)
    print(f"{len(images)} frames ({split} train), {len(classes)} classes, "
          f"{sum(len(b) for b in boxes)} boxes; loaded in {time.time() - t0:.0f} s", flush=True)
    train_n = min(split, args.limit) if args.limit > 0 else split
    model = TinyDetector(len(classes), args.input, args.width)
    t1 = time.time()
    train(model, images[:train_n], boxes[:train_n], args)
    train_s = time.time() - t1
    figures = {}
    if args.eval_train:
        per_t, total_t = evaluate(model, images[:train_n], boxes[:train_n], classes, args.score)
        print_figures("training frames:", per_t, total_t)
        figures["train"] = total_t
    per, total = evaluate(model, images[split:], boxes[split:], classes, args.score)
    print_figures("held-out houses:", per, total)
    os.makedirs(args.out, exist_ok=True)
    export(model, os.path.join(args.out, "model.onnx"), args.input, images[split:])
    with open(os.path.join(args.out, "classes.txt"), "w") as f:
        f.write("\n".join(classes) + "\n")
    report = {"frames": len(images), "train_frames": train_n, "heldout_frames": len(images) - split,
              "classes": len(classes), "parameters": sum(p.numel() for p in model.parameters()),
              "train_seconds": round(train_s), "settings": vars(args),
              "heldout": total, "heldout_per_class": per, **figures,
              "model_bytes": os.path.getsize(os.path.join(args.out, "model.onnx"))}
    with open(os.path.join(args.out, "report.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(json.dumps({k: v for k, v in report.items() if k != "heldout_per_class"}))


if __name__ == "__main__":
    main()
