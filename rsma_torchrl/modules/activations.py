"""Mish in closed form with a hand-written backward: the same function as ``torch.nn.Mish``, fewer transcendentals.

mish(x) = x tanh(softplus(x)). With n = exp(x) and q = n (n + 2), tanh(log(1 + n)) = q / (q + 2), so
mish(x) = x t with t = q / (q + 2): one exp instead of exp, log1p and tanh. Its derivative is
t + 4 x n (n + 1) / (q + 2)^2, computed as written: through 1 - t = 2 / (q + 2) it would cancel in float32
for x above a few units. Beyond x = 20, t is 1 in float32 and float64 (torch's softplus switches to
the identity there too), so x is clamped at 20 inside exp and nothing overflows.

torch's native Mish costs about 100 us forward and 270-300 us forward + backward for a 64 x 256 tensor
on a 2-core Intel (AVX-512) CPU, where a plain elementwise kernel takes 7 us, and 537 us forward + backward
on a 2-core AMD (AVX2) one; this form takes about 200 us there in isolation (and 346 us on the AMD). Inside
a whole GDRS update the gain shrinks to within the noise on the Intel CPU (1.05x GDRS, 0.96x MLP-actor SAC,
median of interleaved rounds), so ``mish='torch'`` stays the default; ``benchmarks/train_throughput.py``
measures both implementations in one run on the machine at hand.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

MISH_IMPLEMENTATIONS = ("fast", "torch")
CLOSED_FORM_MIN_NUMEL = 8192
_EXP_CLAMP = 20.0


def closed_form_mish(x: torch.Tensor, derivative: bool, out: tuple[torch.Tensor, torch.Tensor] | None = None
                     ) -> tuple[torch.Tensor, torch.Tensor | None]:
    """mish(x) in 7 elementwise kernels and, if asked, its derivative in 4 more; written into ``out`` (mish, its
    derivative) where given.

    With d = q + 2 and n (n + 1) = q - n, the derivative is t + 4 x (q - n) / d^2 (one addcdiv).
    """
    clamped = x.clamp(max=_EXP_CLAMP)
    n = torch.exp(clamped)
    q = (n + 2).mul_(n)
    d = q + 2
    t = q / d
    y = torch.mul(x, t, out=None if out is None else out[0])
    if not derivative:
        return y, None
    # beyond the clamp 4 x e^-2x is 0
    return y, torch.addcdiv(t, q.sub_(n).mul_(clamped), d.mul_(d), value=4, out=None if out is None else out[1])


class _Mish(torch.autograd.Function):
    """Closed-form Mish whose forward also computes the derivative, so the backward is one product.

    A classic (ctx-style) Function: the functorch style with ``setup_context`` costs about 100 us more
    per call on a 2-core CPU, about what the closed form saves.
    """

    @staticmethod
    def forward(ctx, x: torch.Tensor) -> torch.Tensor:
        y, derivative = closed_form_mish(x, derivative=True)
        ctx.save_for_backward(derivative)
        return y

    @staticmethod
    def backward(ctx, grad: torch.Tensor) -> torch.Tensor:
        (derivative,) = ctx.saved_tensors
        return grad * derivative


def fast_mish(x: torch.Tensor) -> torch.Tensor:
    """mish(x) = x tanh(softplus(x)), elementwise, equal to ``torch.nn.functional.mish`` to float rounding.

    Tensors below ``CLOSED_FORM_MIN_NUMEL`` elements (a B = 1 collection step, the 32-wide time MLP) go
    to torch's kernel, which is faster where the per-kernel overhead of the closed form dominates, and so
    do tensors inside ``torch.func.vmap`` (DiscreteSACLoss's twin critics, GAE's value calls) that need a
    gradient, which a classic autograd.Function cannot be batched through (a functorch-style one with a
    generated vmap rule cost 4.1 ms against torch's 5.8 ms forward + backward on 2 x [5, 64, 256] and 3.2
    ms against 1.5 ms without gradients). Without autograd (collection, target chains and target critics,
    also inside vmap) the closed form runs as plain tensor ops and the derivative is not computed.
    """
    if x.numel() < CLOSED_FORM_MIN_NUMEL:
        return F.mish(x)
    if not torch.is_grad_enabled() or not (x.requires_grad or torch._C._functorch.is_functorch_wrapped_tensor(x)):
        return closed_form_mish(x, derivative=False)[0]
    if torch._C._functorch.is_functorch_wrapped_tensor(x):
        return F.mish(x)
    return _Mish.apply(x)


class FastMish(nn.Module):
    """``nn.Mish`` computed by ``fast_mish``."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return fast_mish(x)


def mish_class(implementation: str) -> type[nn.Module]:
    """The Mish module of ``implementation``: 'fast' (FastMish) or 'torch' (nn.Mish)."""
    if implementation not in MISH_IMPLEMENTATIONS:
        raise ValueError(f"mish={implementation!r} is invalid: must be one of {MISH_IMPLEMENTATIONS}")
    return FastMish if implementation == "fast" else nn.Mish
