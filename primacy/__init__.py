"""primacy: model-based RL with world model resetting against the primacy bias."""

__version__ = "0.1.0"


def __getattr__(name: str):  # `primacy.train` / `primacy.resume` without importing torch on `import primacy`
    if name in ("train", "resume"):
        from primacy import api

        return getattr(api, name)
    raise AttributeError(name)
