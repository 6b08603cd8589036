#!/usr/bin/env python3
"""nets-gpu: the paper's RPN (models/rpn_paper.json, DESIGN.md) in PyTorch on the same GPU, as a reference point for
pcl_dss's CUDA backend (not a dependency: run by bench/run_nets_gpu.sh on the device only).

Times the forward pass (test phase) on a 1 x 3 x 208 x 208 x 100 input with CUDA events after warm-up (median of 10)
in fp16 and bf16, NCDHW and channels-last (NDHWC) memory formats, cudnn.benchmark on; prints one line per variant
with the peak allocated memory."""
import statistics
import sys

import torch
import torch.nn as nn
import torch.nn.functional as F


class Rpn(nn.Module):
    def __init__(self):
        super().__init__()
        self.conv1 = nn.Conv3d(3, 96, 5, padding=2)
        self.conv2 = nn.Conv3d(96, 192, 3, padding=1)
        self.conv_l1 = nn.Conv3d(192, 192, 1)
        self.score_l1 = nn.Conv3d(192, 8, 2, padding=1)
        self.bbox_l1 = nn.Conv3d(192, 24, 2, padding=1)
        self.conv3 = nn.Conv3d(192, 384, 3, padding=1)
        self.score_l2 = nn.Conv3d(384, 30, 5, padding=2)
        self.bbox_l2 = nn.Conv3d(384, 90, 5, padding=2)

    def forward(self, x):
        x = F.max_pool3d(F.relu(self.conv1(x)), 2)
        x = F.max_pool3d(F.relu(self.conv2(x)), 2)
        l1 = F.relu(self.conv_l1(x))
        c3 = F.max_pool3d(F.relu(self.conv3(x)), 2, stride=1, padding=1)
        return self.score_l1(l1), self.bbox_l1(l1), self.score_l2(c3), self.bbox_l2(c3)


def main():
    torch.backends.cudnn.benchmark = True
    dev = torch.device("cuda")
    print("torch", torch.__version__, "cudnn", torch.backends.cudnn.version(), torch.cuda.get_device_name(0))
    x0 = torch.rand(1, 3, 208, 208, 100, device=dev) * 2 - 1
    for dtype in (torch.float16, torch.bfloat16):
        for fmt in (torch.contiguous_format, torch.channels_last_3d):
            net = Rpn().to(dev, dtype).to(memory_format=fmt).eval()
            x = x0.to(dtype).contiguous(memory_format=fmt)
            torch.cuda.synchronize()
            torch.cuda.reset_peak_memory_stats()
            with torch.no_grad():
                for _ in range(3):
                    out = net(x)
                torch.cuda.synchronize()
                ms = []
                for _ in range(10):
                    a = torch.cuda.Event(enable_timing=True)
                    b = torch.cuda.Event(enable_timing=True)
                    a.record()
                    out = net(x)
                    b.record()
                    b.synchronize()
                    ms.append(a.elapsed_time(b))
            peak = torch.cuda.max_memory_allocated() / 2**30
            print(f"[torch-rpn] {str(dtype).split('.')[-1]} {'ndhwc' if fmt is torch.channels_last_3d else 'ncdhw'} "
                  f"median {statistics.median(ms):.2f} ms min {min(ms):.2f} ms peak {peak:.2f} GiB "
                  f"out {[tuple(o.shape) for o in out]}", flush=True)
            del net, x, out
            torch.cuda.empty_cache()
    return 0


if __name__ == "__main__":
    sys.exit(main())
