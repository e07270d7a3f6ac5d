"""primacy: model-based RL with world model resetting against the primacy bias."""

__version__ = "0.1.0"
