"""n-step returns for the replay buffer: torchrl's MultiStepTransform with the episode's end carried over."""

from __future__ import annotations

from tensordict import TensorDictBase

from rsma_torchrl._torchrl_compat import MultiStepHooks

WINDOW_END = "{}_window_end"


class EpisodeEndMultiStep(MultiStepHooks):
    """MultiStepTransform (the discounted sum of the next n rewards, the observation n steps ahead,
    ``steps_to_next_obs`` for the loss's gamma ** n) whose done flags are those of the window's last step.

    torchrl 0.14's transform keeps the done flags of step t, so a window that reaches the episode's last
    slot would bootstrap from the terminal state; this one carries each done flag under a second name,
    which the transform moves with the observations, and puts it back.
    """

    def transform_steps(self, tensordict: TensorDictBase) -> TensorDictBase | None:
        tensordict = tensordict.clone(False)
        present = [key for key in self.done_keys if ("next", key) in tensordict.keys(True)]
        for key in present:
            tensordict["next", WINDOW_END.format(key)] = tensordict["next", key]
        out = super().transform_steps(tensordict)
        if out is None:
            return None
        for key in present:
            out["next", key] = out["next"].pop(WINDOW_END.format(key))
        return out
