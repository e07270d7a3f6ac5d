"""The errors the command line turns into one line and an exit status.

- :class:`ConfigError` (exit 2): a bad setting or input, found before any work starts.
- :class:`RunError` (exit 1): a run that cannot go on (a full disk, a broken run directory).
- :class:`DivergenceError` (exit 3): a loss, parameter or action became NaN or infinite.
"""

from __future__ import annotations

__all__ = ["ArtifactError", "ConfigError", "DivergenceError", "RunError"]


class ConfigError(ValueError):
    """A bad setting; the CLI prints its message on one line and exits with status 2."""


class RunError(RuntimeError):
    """A run that cannot continue; the CLI prints one line and exits with status 1."""


class DivergenceError(RuntimeError):
    """A non-finite value: the run stops with exit status 3 and keeps its last good checkpoint.

    Args:
        quantity: what was not finite (``sac_critic_loss``, ``parameters of agent.critic``, ``action``).
        step: the env step at which it was found.
        value: the offending value, when it is one number.
    """

    def __init__(self, quantity: str, step: int, value: float | None = None):
        self.quantity, self.step, self.value = quantity, step, value
        shown = "" if value is None else f" ({value})"
        super().__init__(f"non-finite {quantity}{shown} at env step {step}")


class ArtifactError(ConfigError):
    """A replay buffer or policy file (of another run) that is missing or does not fit this run."""
