#!/usr/bin/python3
"""Test vectors for the C++ FCN inference (tests/test_fcn.cpp): network inputs taken from a
`laxray dataset` folder (validation and test tuples, one with a missing-depth patch) and the
outputs PyTorch computes for them, as tests/data/fcn_vectors/{input,output}.npy.

The outputs come from PyTorch running the exported ONNX graph op by op (Conv, BatchNorm, Relu,
Add, Concat, bilinear Resize, Sigmoid: torch.nn.functional on the file's own weights), and,
when the training's state dict (models/fcn.pt) is there, also from the trained nn.Module; the
two must agree to 1e-5 (the export is faithful), and the module's outputs are written.

usage: scripts/fcn_vectors.py --data DIR [--model models/fcn.onnx] [--out tests/data/fcn_vectors]
"""
import argparse
import os

import numpy as np
import onnx
import torch
import torch.nn.functional as F
from onnx import numpy_helper


def pick_inputs(data):
    """four network inputs: validation tuples 0 and 1 (1 with missing depth), test 0 and 3"""
    rows = []
    for split, i in (("val", 0), ("val", 1), ("test", 0), ("test", 3)):
        d = np.load(os.path.join(data, split, "depth.npy"), mmap_mode="r")[i]
        m = np.load(os.path.join(data, split, "mask.npy"), mmap_mode="r")[i]
        rows.append(np.stack([np.asarray(d, np.float32) / 1000.0, np.asarray(m, np.float32)]))
    x = np.stack(rows).astype(np.float32)
    x[1, 0, :8, :16] = 0  # a missing-depth patch
    return x


def attrs(node):
    return {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}


def run_onnx_in_torch(path, x):
    """evaluate an ONNX graph of the ops our FCN exports with torch.nn.functional"""
    graph = onnx.load(path).graph
    values = {t.name: torch.from_numpy(numpy_helper.to_array(t).copy()) for t in graph.initializer}
    values[graph.input[0].name] = torch.from_numpy(x)
    for node in graph.node:
        a = attrs(node)
        ins = [values[n] if n else None for n in node.input]
        op = node.op_type
        if op == "Constant":
            out = torch.from_numpy(numpy_helper.to_array(a["value"]).copy())
        elif op == "Conv":
            pads = a.get("pads", [0, 0, 0, 0])
            assert pads[0] == pads[2] and pads[1] == pads[3], "asymmetric padding"
            out = F.conv2d(ins[0], ins[1], ins[2] if len(ins) > 2 else None,
                           stride=a.get("strides", [1, 1]), padding=pads[:2],
                           dilation=a.get("dilations", [1, 1]), groups=a.get("group", 1))
        elif op == "BatchNormalization":
            out = F.batch_norm(ins[0], ins[3], ins[4], ins[1], ins[2], False, 0.0,
                               a.get("epsilon", 1e-5))
        elif op == "Relu":
            out = F.relu(ins[0])
        elif op == "Sigmoid":
            out = torch.sigmoid(ins[0])
        elif op == "Add":
            out = ins[0] + ins[1]
        elif op == "Concat":
            out = torch.cat(ins, dim=a["axis"])
        elif op == "Resize":
            assert a.get("mode") == b"linear" and a.get("coordinate_transformation_mode") in (
                b"half_pixel", b"pytorch_half_pixel"), "only bilinear half-pixel resizes"
            scales = ins[2].tolist()
            out = F.interpolate(ins[0], scale_factor=scales[2:], mode="bilinear",
                                align_corners=False)
        else:
            raise SystemExit(f"{path}: op {op} is not one the FCN exports")
        values[node.output[0]] = out
    return values[graph.output[0].name].numpy()


def write_vectors(model_path, data, out, module=None):
    x = pick_inputs(data)
    with torch.no_grad():
        y = run_onnx_in_torch(model_path, x)
        if module is not None:
            module.eval()
            y_module = module(torch.from_numpy(x)).numpy()
            diff = float(np.abs(y_module - y).max())
            assert diff <= 1e-5, f"the ONNX graph differs from the module by {diff}"
            y = y_module
    os.makedirs(out, exist_ok=True)
    np.save(os.path.join(out, "input.npy"), x)
    np.save(os.path.join(out, "output.npy"), y.astype(np.float32))
    return x, y


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--model", default="models/fcn.onnx")
    ap.add_argument("--out", default="tests/data/fcn_vectors")
    args = ap.parse_args()
    module = None
    state = os.path.splitext(args.model)[0] + ".pt"
    if os.path.exists(state):
        import json

        from fcn_model import OccupancyFCN
        card = json.load(open(os.path.splitext(args.model)[0] + ".json"))
        module = OccupancyFCN(tuple(card["widths"]))
        module.load_state_dict(torch.load(state))
    x, y = write_vectors(args.model, args.data, args.out, module)
    print(f"{args.out}: {x.shape[0]} vectors, outputs in [{y.min():.4f}, {y.max():.4f}]"
          + (" (module and ONNX graph agree)" if module is not None else " (ONNX graph)"))


if __name__ == "__main__":
    main()
