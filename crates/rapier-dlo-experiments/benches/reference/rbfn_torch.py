"""PyTorch reference of rapier-dlo's RBFN training, for `cargo bench --bench train_speed`.

Same model (Gaussian RBFN, eq. 4; vec(J) = W theta, eq. 3), same loss (smooth-L1 summed over
components, averaged over the batch, eqs. 9-10), same optimiser (Adam, torch defaults), same
batch size, same initial parameters and data (written by the bench as raw little-endian f32).
Prints one JSON line: ms per epoch (median over epochs after the first) and the final loss.

Run by hand: python rbfn_torch.py DIR --threads 1
"""
import argparse
import json
import time

import numpy as np
import torch


def load(directory):
    with open(f"{directory}/header.json") as f:
        h = json.load(f)
    arrays = {}
    for name, shape in h["shapes"].items():
        arrays[name] = torch.from_numpy(np.fromfile(f"{directory}/{name}.f32", dtype="<f4").reshape(shape).copy())
    return h, arrays


def main():
    p = argparse.ArgumentParser()
    p.add_argument("dir")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    h, t = load(a.dir)
    m, l, n = h["m"], h["l"], h["n"]
    phi, xdot, rdot = t["phi"], t["xdot"], t["rdot"]
    mu = t["mu"].clone().requires_grad_(True)
    sigma = t["sigma"].clone().requires_grad_(True)
    w = t["w"].clone().requires_grad_(True)
    opt = torch.optim.Adam([w, mu, sigma], lr=h["learning_rate"])
    rows = phi.shape[0]
    batch = h["batch"]
    beta = h["beta"]
    epoch_ms, losses = [], []
    for _ in range(h["epochs"]):
        start = time.perf_counter()
        order = torch.randperm(rows)
        total = 0.0
        for s in range(0, rows, batch):
            idx = order[s : s + batch]
            x, v, r = phi[idx], xdot[idx], rdot[idx]
            dist = (x * x).sum(1, keepdim=True) + (mu * mu).sum(1) - 2.0 * x @ mu.T
            theta = torch.exp(-dist.clamp_min(0.0) / (sigma * sigma))
            out = (theta @ w.T).reshape(-1, m, n, l)
            pred = torch.einsum("bicj,bc->bij", out, r).reshape(-1, m * l)
            loss = torch.nn.functional.smooth_l1_loss(pred, v, reduction="sum", beta=beta) / idx.shape[0]
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += loss.item() * idx.shape[0]
        epoch_ms.append((time.perf_counter() - start) * 1e3)
        losses.append(total / rows)
    steady = sorted(epoch_ms[1:] or epoch_ms)
    print(json.dumps({
        "ms_per_epoch": steady[len(steady) // 2],
        "final_loss": losses[-1],
        "threads": a.threads,
        "torch": torch.__version__,
    }))


if __name__ == "__main__":
    main()
