#!/usr/bin/python3
"""Train the learned occupancy perception (paper section IV-A) on a `laxray dataset` folder.

A fully convolutional network with a ResNet backbone (BasicBlock encoder, skip-connected
decoder) maps the network input of perception/net_input.hpp -- channel 0 the nearest depth of
each block in metres (0 = missing), channel 1 the target mask -- to one occupancy map per
target aspect ratio (0.5, 1, 2, 3, 4: X-RAY's one channel per ratio), each in [0, 1] after a
sigmoid and compared with the oracle's distribution scaled to a maximum of 1.

Writes models/NAME.onnx (static 1 x 2 x H x W input, as OpenCV DNN needs), models/NAME.json
(the model card) and tests/data/NAME_vectors/*.npy (inputs and PyTorch outputs the C++ test
compares against). Run through scripts/train_fcn, which sets the CPU fixes of FIELD_NOTES.
Reads the dataset with numpy alone: DIR/<split>/{depth,mask,label}.npy and meta.json.
"""
import argparse
import json
import os
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

from fcn_model import RATIOS, OccupancyFCN, to_input
from fcn_vectors import write_vectors


def load_split(root, split, limit=None):
    """(depth u16 mm, mask u8, label u8) arrays of one split, memory-mapped"""
    d = np.load(os.path.join(root, split, "depth.npy"), mmap_mode="r")
    m = np.load(os.path.join(root, split, "mask.npy"), mmap_mode="r")
    l = np.load(os.path.join(root, split, "label.npy"), mmap_mode="r")
    if limit is not None:
        d, m, l = d[:limit], m[:limit], l[:limit]
    return d, m, l


def predicted_flags(root, split, count):
    """True for the tuples that are predicted observations (DER-n's images), per meta.json"""
    tuples = json.load(open(os.path.join(root, split, "meta.json")))["tuples"][:count]
    return np.array([t.get("kind", "observed") == "predicted" for t in tuples], dtype=bool)


def subset(split, index):
    """the tuples `index` (sorted) of a (depth, mask, label) split"""
    return tuple(a[index] for a in split)


def iou(pred, gt, threshold=0.1, tolerance=0.2):
    """The paper's IoU (section VI-A, after X-RAY) of one map against the ground truth, both
    scaled to a maximum of 1: positives are pixels above `threshold`; a pixel matches when it is
    within `tolerance` of the ground truth; IoU = matched positives / (pixels - matched
    negatives). Same definition as tools/perception_eval.cpp."""
    p = pred / pred.max() if pred.max() > 0 else pred
    g = gt / gt.max() if gt.max() > 0 else gt
    positive = p > threshold
    match = np.abs(p - g) <= tolerance
    tp = np.count_nonzero(positive & match)
    tn = np.count_nonzero(~positive & match)
    rest = p.size - tn
    return 1.0 if rest == 0 else tp / rest


def evaluate(model, split, batch=64):
    """mean IoU per aspect-ratio channel over a split"""
    d, m, l = split
    was_training = model.training
    model.eval()
    scores = [[] for _ in RATIOS]
    with torch.no_grad():
        for b in range(0, len(d), batch):
            out = model(to_input(d[b:b + batch], m[b:b + batch])).numpy()
            lab = np.asarray(l[b:b + batch], dtype=np.float32) / 255.0
            for i in range(out.shape[0]):
                for r in range(len(RATIOS)):
                    scores[r].append(iou(out[i, r], lab[i, r]))
    model.train(was_training)
    per_ratio = [float(np.mean(s)) for s in scores]
    return float(np.mean(per_ratio)), per_ratio


def channel_peaks(model, split, batch=64):
    """(N, 5) maximum of each output channel, and whether the label channel is all zero"""
    d, m, l = split
    model.eval()
    peaks, zero = [], []
    with torch.no_grad():
        for b in range(0, len(d), batch):
            out = model(to_input(d[b:b + batch], m[b:b + batch])).numpy()
            peaks.append(out.reshape(out.shape[0], out.shape[1], -1).max(axis=2))
            lab = np.asarray(l[b:b + batch])
            zero.append(lab.reshape(lab.shape[0], lab.shape[1], -1).max(axis=2) == 0)
    return np.concatenate(peaks), np.concatenate(zero)


def zero_rates(peaks, zero, threshold):
    """(recall: share of all-zero labels the network calls zero, precision: share of its zero
    calls that are right, false-zero rate: share of labels with mass it calls zero)"""
    said = peaks < threshold
    recall = float(np.mean(said[zero])) if zero.any() else 0.0
    precision = float(np.mean(zero[said])) if said.any() else 1.0
    false_zero = float(np.mean(said[~zero])) if (~zero).any() else 0.0
    return recall, precision, false_zero


def calibrate_zero(peaks, zero, min_precision=0.9):
    """the channel-maximum threshold below which a predicted image has no mass: the one with
    the best recall on the validation split's predicted tuples among those whose zero calls are
    right at least `min_precision` of the time (DER-n takes a wrong "nowhere to hide" for a
    sure win, so precision comes first); 0 (the rule off) when none is"""
    best = (0.0, 0.0)
    for t in np.arange(0.02, 0.99, 0.01):
        recall, precision, _ = zero_rates(peaks, zero, t)
        if precision >= min_precision and recall > best[0] + 1e-12:
            best = (recall, float(round(t, 2)))
    return best[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True, help="laxray dataset folder")
    ap.add_argument("--out", default="models", help="folder for NAME.onnx and NAME.json")
    ap.add_argument("--name", default="fcn", help="file stem of the model and its card")
    ap.add_argument("--vectors", default=None,
                    help="test vector folder (default tests/data/NAME_vectors)")
    ap.add_argument("--epochs", type=float, default=10.0)
    ap.add_argument("--widths", default="24,48,96,128", help="channels of the four stages")
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--limit", type=int, default=None, help="use only the first N tuples per split")
    ap.add_argument("--eval-limit", type=int, default=2000, help="validation tuples per epoch")
    args = ap.parse_args()
    if args.vectors is None:
        args.vectors = os.path.join("tests", "data", args.name + "_vectors")

    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    meta = json.load(open(os.path.join(args.data, "dataset.json")))
    height, width = meta["height"], meta["width"]
    assert meta["aspect_ratios"] == RATIOS, "dataset aspect ratios differ from the model's"

    # the training split in memory (a few GB); validation and test stay memory-mapped
    t_load = time.time()
    train = [np.ascontiguousarray(a) for a in load_split(args.data, "train", args.limit)]
    val_all = load_split(args.data, "val", args.limit)
    test_all = load_split(args.data, "test", args.limit)
    # the IoU is the paper's, over real observations; predicted tuples are scored apart
    val_pred = predicted_flags(args.data, "val", len(val_all[0]))
    test_pred = predicted_flags(args.data, "test", len(test_all[0]))
    val = subset(val_all, np.flatnonzero(~val_pred))
    test = subset(test_all, np.flatnonzero(~test_pred))
    n = len(train[0])
    print(f"train {n}, val {len(val[0])}, test {len(test[0])} observed tuples of {width}x{height} "
          f"(+{int(val_pred.sum())}/{int(test_pred.sum())} predicted); "
          f"loaded in {time.time() - t_load:.0f} s", flush=True)

    widths = tuple(int(w) for w in args.widths.split(","))
    model = OccupancyFCN(widths)
    params = sum(p.numel() for p in model.parameters())
    steps = int(args.epochs * n / args.batch)
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=args.lr, total_steps=steps, pct_start=0.1)
    print(f"{params} parameters, {steps} steps of {args.batch}", flush=True)

    t0 = time.time()
    history = []
    best = (-1.0, None)
    steps_per_epoch = max(1, n // args.batch)
    step = 0
    while step < steps:
        order = rng.permutation(n)
        for b in range(0, n - args.batch + 1, args.batch):
            if step >= steps:
                break
            idx = np.sort(order[b:b + args.batch])
            x = to_input(train[0][idx], train[1][idx])
            y = torch.from_numpy(train[2][idx].astype(np.float32) / 255.0)
            # left-right mirror: the shelf and the camera range are symmetric about x = 0
            flip = torch.from_numpy(rng.random(len(idx)) < 0.5)
            x[flip] = x[flip].flip(-1)
            y[flip] = y[flip].flip(-1)
            loss = F.binary_cross_entropy_with_logits(model.logits(x), y)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            step += 1
            if step % 50 == 0:
                el = time.time() - t0
                print(f"step {step}/{steps} loss {loss.item():.5f} {el / step:.2f} s/step "
                      f"eta {el / step * (steps - step) / 60:.0f} min", flush=True)
            if step % steps_per_epoch == 0 or step == steps:
                v, _ = evaluate(model, tuple(a[:args.eval_limit] for a in val))
                history.append({"step": step, "seconds": time.time() - t0, "val_iou": v})
                print(f"epoch {step / steps_per_epoch:.2f}: val IoU {v:.4f}", flush=True)
                if v > best[0]:
                    best = (v, {k: t.clone() for k, t in model.state_dict().items()})
    train_seconds = time.time() - t0
    model.load_state_dict(best[1])
    model.eval()

    val_iou, val_per = evaluate(model, val)
    test_iou, test_per = evaluate(model, test)
    print(f"val IoU {val_iou:.4f} {val_per}\ntest IoU {test_iou:.4f} {test_per}", flush=True)

    # DER-n's "nowhere left to hide": a threshold on the channel maximum, from validation
    hypothetical = None
    if val_pred.any():
        vp, vz = channel_peaks(model, subset(val_all, np.flatnonzero(val_pred)))
        zero_below = calibrate_zero(vp, vz)
        hypothetical = {"zero_below": zero_below,
                        "rule": "on a predicted image, a channel whose maximum is below "
                                "zero_below means no mass (the target would have been seen); "
                                "the best validation recall with precision >= 0.9"}
        for name, peaks_zero in (("val", (vp, vz)),
                                 ("test", channel_peaks(model, subset(test_all, np.flatnonzero(test_pred)))
                                  if test_pred.any() else None)):
            if peaks_zero is None:
                continue
            recall, precision, false_zero = zero_rates(*peaks_zero, zero_below)
            hypothetical[name] = {"pairs": int(peaks_zero[1].size),
                                  "zero_pairs": int(peaks_zero[1].sum()),
                                  "zero_recall": recall, "zero_precision": precision,
                                  "false_zero_rate": false_zero}
        if zero_below == 0:
            hypothetical["note"] = ("no threshold reached precision 0.9 on validation: the rule "
                                    "is off for this model")
        print(f"hypothetical: {hypothetical}", flush=True)

    # ONNX with a static input shape (OpenCV DNN rejects dynamic axes); the weights also as a
    # PyTorch state dict (not committed) so that test vectors can be regenerated
    model.eval()
    os.makedirs(args.out, exist_ok=True)
    torch.save(model.state_dict(), os.path.join(args.out, args.name + ".pt"))
    onnx_path = os.path.join(args.out, args.name + ".onnx")
    dummy = torch.zeros(1, 2, height, width)
    torch.onnx.export(model, dummy, onnx_path + ".tmp", input_names=["input"],
                      output_names=["occupancy"], opset_version=11, do_constant_folding=True)
    os.replace(onnx_path + ".tmp", onnx_path)

    # test vectors: dataset inputs with the module's outputs, checked against the ONNX graph
    write_vectors(onnx_path, args.data, args.vectors, model)

    card = {
        "format": "laxray.model/1",
        "file": args.name + ".onnx",
        "architecture": "ResNet-BasicBlock FCN, U-Net skips, sigmoid output",
        "widths": list(widths),
        "parameters": params,
        "input": {"shape": [1, 2, height, width], "channels": ["depth_m", "target_mask"]},
        "output": {"shape": [1, len(RATIOS), height, width], "aspect_ratios": RATIOS},
        "dataset": {"path": args.data, "seed": meta["seed"], "scenes": meta["scenes"],
                    "test_scenes": meta["test_scenes"], "counts": meta["counts"],
                    "views": meta["views"],
                    "predicted_per_view": meta.get("predicted_per_view", 0),
                    "version": meta["version"],
                    "family": meta.get("family", "paper"),
                    "test_family": meta.get("test_family", "paper")},
        "training": {"epochs": args.epochs, "steps": steps, "batch": args.batch,
                     "optimizer": "AdamW, one-cycle lr", "max_lr": args.lr,
                     "loss": "binary cross-entropy against the oracle map scaled to max 1",
                     "augmentation": "left-right mirror", "threads": args.threads,
                     "seed": args.seed, "seconds": round(train_seconds, 1),
                     "torch": torch.__version__, "history": history,
                     "command": "scripts/train_fcn " + " ".join(sys.argv[1:])},
        "iou": {"definition": "paper VI-A: positives > 0.1 of max, match within 0.2",
                "val": val_iou, "val_per_ratio": val_per,
                "test": test_iou, "test_per_ratio": test_per},
    }
    # the C++ perception zeroes output below 0.1 of the channel's maximum before normalising (the
    # IoU's positive threshold): the sigmoid's tiny output over the whole image holds ~5 % of the
    # mass, and without the floor DER-n lost ~16 points (README, learned perception)
    card["floor"] = 0.1
    if hypothetical is not None:
        card["hypothetical"] = hypothetical
    card_path = os.path.join(args.out, args.name + ".json")
    with open(card_path + ".tmp", "w") as f:
        json.dump(card, f, indent=2)
        f.write("\n")
    os.replace(card_path + ".tmp", card_path)
    print(f"wrote {onnx_path} ({os.path.getsize(onnx_path)} bytes) in {train_seconds:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
