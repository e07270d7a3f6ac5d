"""Atari games for DreamerV2 under the Atari 100k protocol, wrapping ``ale-py`` directly.

``atari/GAME`` (``atari/pong``, ``atari/ms_pacman``; ale-py's ROM ids, all bundled). The
protocol (REFERENCE §3; as SPR, BBF and DreamerV3 use it), every item set here explicitly
rather than inherited from a gymnasium wrapper's defaults:

- no sticky actions (``atari.sticky=0``; the ALE v5 envs default to 0.25);
- up to 30 random no-ops after each reset (``atari.noop_max``);
- frame skip = ``action_repeat`` (4), the observation the pixel-wise max of the last two
  frames, converted to grayscale and resized to 64×64 (area interpolation): ``[1, 64, 64]``
  uint8 (``atari.grayscale=false`` gives ``[3, 64, 64]``);
- the minimal action set (discrete actions, one-hot to the agent);
- episodes capped at 108,000 frames = 27,000 agent steps (``atari.max_frames``);
- no reward clipping here (DreamerV2 squashes rewards with tanh in its loss:
  ``reward_transform``), no fire-on-reset, no frame stacking (the RSSM is the memory), no
  84×84 resize, and no episode end at a life loss unless ``atari.terminal_on_life_loss``.

A snapshot holds the ALE system state with its RNG (``cloneState(include_rng=True)``),
the no-op RNG, the last frame of the max-pool and the frame counter: a restored env
continues bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from primacy.errors import ConfigError
from primacy.fields import at_least, in_range, positive, setting

__all__ = ["ATARI_100K", "AtariConfig", "AtariEnv"]

ATARI_100K = ("alien", "amidar", "assault", "asterix", "bank_heist", "battle_zone", "boxing", "breakout",
              "chopper_command", "crazy_climber", "demon_attack", "freeway", "frostbite", "gopher", "hero",
              "jamesbond", "kangaroo", "krull", "kung_fu_master", "ms_pacman", "pong", "private_eye", "qbert",
              "road_runner", "seaquest", "up_n_down")
"""The 26 games of the Atari 100k benchmark (ale-py ROM ids)."""


@dataclass(frozen=True)
class AtariConfig:
    """Atari 100k protocol (``atari.*``)."""

    noop_max: int = setting(30, "random no-ops at each reset, up to this many")
    sticky: float = setting(0.0, "sticky-action probability (100k protocol: 0; ALE v5 default 0.25)")
    max_frames: int = setting(108_000, "episode cap in frames (27,000 agent steps at frame skip 4)")
    grayscale: bool = setting(True, "grayscale images (DreamerV2 Atari)")
    terminal_on_life_loss: bool = setting(False, "end training episodes at a life loss (100k protocol: no)")

    def __post_init__(self) -> None:
        at_least("atari.noop_max", self.noop_max, 0)
        in_range("atari.sticky", self.sticky, 0.0, 1.0)
        positive("atari.max_frames", self.max_frames)


def _ale():
    from ale_py import ALEInterface, LoggerMode

    ALEInterface.setLoggerMode(LoggerMode.Error)
    return ALEInterface()


def known_games() -> list[str]:
    from ale_py import roms

    return sorted(roms.get_all_rom_ids())


class AtariEnv:
    """One Atari game.

    Args:
        game: ale-py ROM id.
        seed: seeds ALE and the no-op draws.
        cfg: the protocol settings.
        frame_skip: frames per agent step.
        size: image side (64).
    """

    backend = "ale"
    discrete = True

    def __init__(self, game: str, seed: int, cfg: AtariConfig, frame_skip: int, size: int = 64):
        from ale_py import roms

        if game not in roms.get_all_rom_ids():
            raise ConfigError(f"atari game {game!r} is not one of ale-py's ROMs (e.g. {', '.join(ATARI_100K[:4])})")
        self.cfg, self.skip, self.size = cfg, frame_skip, size
        self.ale = ale = _ale()
        ale.setInt("random_seed", seed % 2**31)
        ale.setFloat("repeat_action_probability", cfg.sticky)
        ale.setInt("frame_skip", 1)
        ale.setInt("max_num_frames_per_episode", cfg.max_frames)
        ale.loadROM(roms.get_rom_path(game))
        self.actions = ale.getMinimalActionSet()
        self.act_dim = len(self.actions)
        self.rng = np.random.default_rng(seed)
        h, w = ale.getScreenDims()
        channels = 1 if cfg.grayscale else 3
        self._frames = np.zeros((2, h, w, channels), np.uint8)
        self.obs_shape, self.obs_dtype = (channels, size, size), np.dtype(np.uint8)
        self.lives = 0

    def _grab(self, slot: int) -> None:
        if self.cfg.grayscale:
            self.ale.getScreenGrayscale(self._frames[slot, :, :, 0])
        else:
            self.ale.getScreenRGB(self._frames[slot])

    def _obs(self) -> np.ndarray:
        import cv2

        frame = np.maximum(self._frames[0], self._frames[1])
        small = cv2.resize(frame, (self.size, self.size), interpolation=cv2.INTER_AREA)
        return np.ascontiguousarray(small.reshape(self.size, self.size, -1).transpose(2, 0, 1))

    def reset(self) -> np.ndarray:
        self.ale.reset_game()
        for _ in range(int(self.rng.integers(1, self.cfg.noop_max + 1)) if self.cfg.noop_max else 0):
            self.ale.act(self.actions[0])
            if self.ale.game_over():
                self.ale.reset_game()
        self._grab(0)
        self._frames[1] = self._frames[0]
        self.lives = self.ale.lives()
        return self._obs()

    def step(self, action: int | np.ndarray) -> tuple[np.ndarray, float, bool, bool]:
        """``action``: an index into the minimal action set, or its one-hot → ``(obs, reward, terminal, last)``."""
        a = int(np.argmax(action)) if np.ndim(action) else int(action)
        reward = 0.0
        for i in range(self.skip):  # the last two frames go into the max-pool
            reward += self.ale.act(self.actions[a])
            if i >= self.skip - 2:
                self._grab(i - (self.skip - 2))
            if self.ale.game_over():
                if i < self.skip - 1:  # ended early: pool the final frame with itself (or the one before)
                    self._grab(1)
                    if i < self.skip - 2:
                        self._frames[0] = self._frames[1]
                break
        if self.skip == 1:  # one frame per step: it is pooled with itself
            self._frames[0] = self._frames[1]
        over = self.ale.game_over()
        lives = self.ale.lives()
        lost = self.cfg.terminal_on_life_loss and lives < self.lives
        self.lives = lives
        truncated = self.ale.game_truncated()
        terminal = bool((over and not truncated) or lost)
        return self._obs(), reward, terminal, bool(over or truncated or lost)

    # ------------------------------------------------------------------ snapshots
    def snapshot(self) -> dict[str, Any]:
        raw = self.ale.cloneState(include_rng=True).serialize()
        return {"ale": np.frombuffer(raw, np.uint8).copy(), "rng": self.rng.bit_generator.state,
                "frames": self._frames.copy(), "lives": self.lives}

    def restore(self, state: dict[str, Any]) -> None:
        from ale_py import ALEState

        self.ale.restoreState(ALEState(np.asarray(state["ale"], np.uint8).tobytes()))
        self.rng.bit_generator.state = state["rng"]
        self._frames[:] = state["frames"]
        self.lives = int(state["lives"])
