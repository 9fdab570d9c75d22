"""The reverse chain's T denoising steps as one forward and one hand-written backward (``chain=fused``).

Under torch's autograd every step of ``ReverseDiffusion`` records a dozen graph nodes, and each of its three
weights receives T small gradient products that the engine adds up one by one. Here the forward runs the T steps
with autograd off, keeps each step's layer inputs and Mish derivatives, and the backward walks the steps back
once, then forms each weight's gradient as one matrix product over all T x m rows. The same function and the same
gradient up to float rounding (the sums run in another order), so a run with it is not the autograd run to the
bit: an option, off by default. Only the paper's form of the chain is fused (no ``x0_bound``, no saturation
penalty); ``ReverseDiffusion`` refuses the others by name.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from rsma_torchrl.modules.activations import CLOSED_FORM_MIN_NUMEL, closed_form_mish

CHAIN_IMPLEMENTATIONS = ("autograd", "fused")


def _affine(base: torch.Tensor, x: torch.Tensor, weight: torch.Tensor, out: torch.Tensor | None = None
            ) -> torch.Tensor:
    """base + x W^T for one network (x [m, in], W [out, in]) or a population (x [P, m, in], W [P, out, in], base
    broadcast to [P, m, out]), into ``out`` where given."""
    if weight.dim() == 2:
        return torch.addmm(base, x, weight.t(), out=out)
    return torch.baddbmm(base, x, weight.transpose(1, 2), out=out)


def _back(grad: torch.Tensor, weight: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
    """The gradient of x W^T's input, grad W, into ``out``."""
    return torch.mm(grad, weight, out=out) if weight.dim() == 2 else torch.bmm(grad, weight, out=out)


def _weight_gradient(grads: torch.Tensor, inputs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The gradients of W and b summed over every step and row: grads [(P,) T, m, out], inputs [(P,) T, m, in]
    (member-major, so each member's rows are one block) -> ([(P,) out, in], [(P,) out]), one matrix product."""
    if grads.dim() == 3:
        g, x = grads.reshape(-1, grads.shape[-1]), inputs.reshape(-1, inputs.shape[-1])
        return torch.mm(g.t(), x), g.sum(0)
    g, x = grads.flatten(1, 2), inputs.flatten(1, 2)
    return torch.bmm(g.transpose(1, 2), x), g.sum(1)


def _step_buffer(like: torch.Tensor, steps: int) -> torch.Tensor:
    """An empty [T, m, dim] buffer for one network's ``like`` [m, dim], [P, T, m, dim] for a population's [P, m,
    dim]: a member's T x m rows in one block."""
    return like.new_empty((steps, *like.shape) if like.dim() == 2 else (like.shape[0], steps, *like.shape[1:]))


def _at(buffer: torch.Tensor, row: int) -> torch.Tensor:
    """Step row ``row`` of a ``_step_buffer``: [m, dim] or [P, m, dim]."""
    return buffer[row] if buffer.dim() == 3 else buffer[:, row]


def _member_bias(bias: torch.Tensor) -> torch.Tensor:
    """A layer's bias as ``_affine``'s base: [out] for one network, [P, 1, out] for a population."""
    return bias if bias.dim() == 1 else bias.unsqueeze(1)


class _Mish:
    """Mish and what its backward needs: with 'fast' the closed form computes the derivative in the forward (without
    a backward to feed, tensors below ``CLOSED_FORM_MIN_NUMEL`` take torch's kernel, as ``fast_mish``); with 'torch'
    the pre-activation is kept for aten's own ``mish_backward``."""

    def __init__(self, implementation: str) -> None:
        self.fast = implementation == "fast"

    def __call__(self, x: torch.Tensor, out: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
        """mish(x); with ``out`` (mish, kept) also what the backward reads, both written there."""
        if out is None:
            return closed_form_mish(x, False)[0] if self.fast and x.numel() >= CLOSED_FORM_MIN_NUMEL else F.mish(x)
        if self.fast:
            return closed_form_mish(x, True, out)[0]
        out[1].copy_(x)
        return torch.ops.aten.mish.out(x, out=out[0])

    def backward(self, grad: torch.Tensor, kept: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
        """The gradient of mish's input from its output's ``grad``, into ``out``."""
        if self.fast:
            return torch.mul(grad, kept, out=out)
        return out.copy_(torch.ops.aten.mish_backward(grad, kept))


def _rows(saved: dict[str, torch.Tensor] | None, row: int, *names: str) -> tuple[torch.Tensor, ...] | None:
    """Row ``row`` of each saved buffer ``names``, where ``run_chain`` keeps them."""
    return None if saved is None else tuple(_at(saved[name], row) for name in names)


SAVED = ("z", "a1", "k1", "a2", "k2", "tanh")  # per step: its z, each Mish's output and kept value, tanh's derivative


def run_chain(conditions: torch.Tensor, noise: torch.Tensor, w_z: torch.Tensor, hidden: tuple[torch.Tensor, ...],
              step_weights, eps_tanh: bool, mish: str, keep: bool = False):
    """z_0 of the reverse chain, steps t = T..1: eps = tanh(denoiser(z_t, t)), z <- a z - b eps + noise_weight
    noise (``ReverseDiffusion.forward``'s update). ``conditions`` [T, (P,) m, H] is the denoiser's
    ``condition`` (row t - 1 for step t), ``noise`` [T, (P,) m, dim] the chain's draws, ``hidden`` (W2, b2, W3,
    b3). With ``keep``, also what ``FusedChain.backward`` reads (``SAVED``, the tanh's derivative only with
    ``eps_tanh``), each a ``_step_buffer`` with row t - 1 for step t, as the conditions."""
    w2, b2, w3, b3 = hidden
    b2, b3 = _member_bias(b2), _member_bias(b3)
    activation = _Mish(mish)
    steps = conditions.shape[0]
    z = noise[0]
    saved = None
    if keep:
        saved = {name: _step_buffer(conditions[0] if name in ("a1", "k1", "a2", "k2") else z, steps)
                 for name in (SAVED if eps_tanh else SAVED[:-1])}
        _at(saved["z"], steps - 1).copy_(z)
        ones = torch.ones_like(z)
    for k, (a, b, _scale, _x0_weight, noise_weight) in enumerate(step_weights):
        row = steps - 1 - k
        a1 = activation(_affine(conditions[row], z, w_z), _rows(saved, row, "a1", "k1"))
        a2 = activation(_affine(b2, a1, w2), _rows(saved, row, "a2", "k2"))
        eps = _affine(b3, a2, w3)
        if eps_tanh:
            eps = torch.tanh(eps)
            if keep:
                torch.addcmul(ones, eps, eps, value=-1, out=_at(saved["tanh"], row))
        z = torch.mul(z, a, out=_at(saved["z"], row - 1) if keep and row else None).add_(eps, alpha=-b)
        if noise_weight:
            z.add_(noise[k + 1], alpha=noise_weight)
    return (z, saved) if keep else z


class FusedChain(torch.autograd.Function):
    """``run_chain`` with gradients to the conditions and the denoiser's z, hidden and output weights."""

    @staticmethod
    def forward(ctx, conditions, noise, w_z, w2, b2, w3, b3, step_weights, eps_tanh, mish):
        z, saved = run_chain(conditions, noise, w_z, (w2, b2, w3, b3), step_weights, eps_tanh, mish, keep=True)
        ctx.save_for_backward(w_z, w2, w3, *saved.values())
        ctx.step_weights, ctx.eps_tanh, ctx.mish = step_weights, eps_tanh, mish
        return z

    @staticmethod
    def backward(ctx, grad):
        w_z, w2, w3, zs, a1s, k1s, a2s, k2s, *tanh = ctx.saved_tensors
        activation = _Mish(ctx.mish)
        steps = len(ctx.step_weights)
        g_out, g_hidden, g_first = torch.empty_like(zs), torch.empty_like(a2s), torch.empty_like(a1s)
        g_z = grad
        for k in reversed(range(steps)):
            row = steps - 1 - k
            a, b = ctx.step_weights[k][:2]
            out, hidden, first = _at(g_out, row), _at(g_hidden, row), _at(g_first, row)
            if ctx.eps_tanh:
                torch.mul(g_z, _at(tanh[0], row), out=out).mul_(-b)
            else:
                torch.mul(g_z, -b, out=out)
            activation.backward(_back(out, w3, hidden), _at(k2s, row), hidden)
            activation.backward(_back(hidden, w2, first), _at(k1s, row), first)
            if k:
                g_z = torch.add(g_z * a, _back(first, w_z, torch.empty_like(g_z)))
        g_w3, g_b3 = _weight_gradient(g_out, a2s)
        g_w2, g_b2 = _weight_gradient(g_hidden, a1s)
        g_wz = _weight_gradient(g_first, zs)[0]
        g_conditions = g_first if g_first.dim() == 3 else g_first.transpose(0, 1)
        return g_conditions, None, g_wz, g_w2, g_b2, g_w3, g_b3, None, None, None
