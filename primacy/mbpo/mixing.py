"""MBPO's SAC batches: a ``real_ratio`` share of D_env and the rest from D_model.

All batches of one env step's ``U_a`` updates are drawn in one call per buffer.
"""

from __future__ import annotations

import torch

from primacy.data.replay import ReplayBuffer

__all__ = ["BatchMixer"]


class BatchMixer:
    """Draws ``n`` SAC batches of ``batch_size``: ``int(batch_size·real_ratio)`` real transitions
    and the rest model ones; all real while D_model is empty.

    Args:
        env_buffer: D_env.
        model_buffer: D_model.
        real_ratio: share of real data (official MBPO: 0.05).
        batch_size: SAC's minibatch size.
    """

    def __init__(self, env_buffer: ReplayBuffer, model_buffer: ReplayBuffer, real_ratio: float, batch_size: int):
        self.env_buffer, self.model_buffer = env_buffer, model_buffer
        self.real_ratio, self.batch_size = real_ratio, batch_size

    def __call__(self, n: int, generator: torch.Generator) -> dict[str, torch.Tensor]:
        """``{field: [n, batch_size, ...]}``."""
        b = self.batch_size
        n_real = b if len(self.model_buffer) == 0 else int(b * self.real_ratio)
        batch = self.env_buffer.sample(n * n_real, generator)
        if n_real == b:
            return {k: v.view(n, b, *v.shape[1:]) for k, v in batch.items()}
        fake = self.model_buffer.sample(n * (b - n_real), generator)
        return {k: torch.cat([batch[k].view(n, n_real, *batch[k].shape[1:]),
                              fake[k].view(n, b - n_real, *fake[k].shape[1:])], 1) for k in batch}
