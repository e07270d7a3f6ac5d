"""World model resetting: :class:`ResetSpec` says what to reset, :func:`reset_` does it.

The paper's operator (Sec. "Reset the world model instead of the agent", Algorithm 1)
re-initialises the last 2 hidden layers of all 7 dynamics-ensemble members. The general form
here also covers the first/random-layer and member-subset variants of Appendix C ("When and
how to apply model reset"), the EMA reset used for DreamerV2 (α = 0.8), and the full agent
reset of Nikishin et al. (2022) (``layers="all", optimizer="fresh"``).

A *layer* is any module with parameters of its own; its fresh values come from its own
initialiser (``nn/init.py``: Linear, EnsembleLinear, Conv, GRU, LayerNorm, ...), and a layer
with no initialiser raises instead of being skipped. Layers are named by their qualified
module path relative to the module passed to :func:`reset_` (``hidden.2``, ``net.head``).

**The optimizer state of reset weights.** The default, ``optimizer="auto"``, gives the reset
weights a new optimizer state, as the code of the resets the paper builds on does: Nikishin
et al. (2022) build a whole new agent, optimizer included, for their SAC resets, and re-create
the optimizer state (zero moments, step count from 0) of the reset parts in their SPR resets;
the shrink-and-perturb resets of that code line (SR-SPR, BBF) do the same for the blended
layers. The paper and its cited code bases are silent. So ``auto`` is ``fresh`` where a reset
covers whole tensors (every member, or one seed's whole block) and ``reset`` where it covers
only some members of a tensor, which has one step counter. The others are one setting away:

- ``optimizer="fresh"`` forgets the whole state of fully reset tensors (step 0, zero
  moments: exactly a new optimizer for them); refused where only some members are reset;
- ``optimizer="reset"`` zeroes the moments of the reset entries but keeps each tensor's step
  count ``t``. With ``t`` large, bias correction is ~1, so the first update after the reset is
  ``lr·(1−β1)/sqrt(1−β2) ≈ 3.2·lr`` per entry (β = 0.9, 0.999) instead of ``lr``, and stays
  above ``lr`` for a few hundred steps while the second moment refills;
- ``optimizer="keep"`` leaves the state alone (an in-place blend, the optimizer untouched).
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from functools import cached_property

import torch
from torch import nn

from primacy.fields import setting
from primacy.nn.ensemble import EnsembleLinear
from primacy.nn.init import fresh_parameters, has_initialiser

__all__ = ["OptimizerReset", "ResetInit", "ResetReport", "ResetSpec", "reset_"]

_SELECTORS = ("last", "first", "random")
_MOMENTS = ("exp_avg", "exp_avg_sq", "max_exp_avg_sq")  # Adam/AdamW
_LAYERS_HELP = "use last:K, first:K, random:K (each may end in +head), all or module names"


class ResetInit(str, Enum):
    """Where a reset's fresh values come from."""

    own = "own"  # each layer's own initialiser (the one the network was built with)
    torch_default = "torch_default"  # PyTorch's default for the layer type: U(±1/sqrt(fan_in)) for linear layers


class OptimizerReset(str, Enum):
    """What happens to the optimizer state of reset entries."""

    auto = "auto"  # fresh where whole tensors are reset, reset where only some members of a tensor are
    reset = "reset"  # zero the moments of exactly the reset entries; step counters keep counting
    keep = "keep"  # leave the state alone
    fresh = "fresh"  # forget the whole state of fully reset tensors (moments and step counter)


def _as_int(x: object, msg: str) -> int:
    if isinstance(x, bool):
        raise ValueError(msg)
    try:
        return int(x.strip()) if isinstance(x, str) else operator.index(x)
    except (TypeError, ValueError):
        raise ValueError(msg) from None


def _normalise_layers(layers: object) -> str:
    """A list of names becomes ``"a,b"``; a string stays as it is."""
    if isinstance(layers, str):
        return layers
    if isinstance(layers, Sequence) and all(isinstance(n, str) and n and "," not in n for n in layers):
        return ",".join(layers)
    raise ValueError(f"layers={layers!r}: {_LAYERS_HELP}")


def _normalise_members(members: object) -> str:
    """A count becomes ``"3"``, indices ``"0,3,5"`` (one index: ``"3,"``); a string stays."""
    if isinstance(members, str):
        return members
    if isinstance(members, Sequence):
        return ",".join(str(_as_int(m, f"members={members!r}: indices must be integers")) for m in members) + (
            "," if len(members) == 1 else "")
    return str(_as_int(members, f"members={members!r}: use 'all', a count of members, or indices like '0,3,5'"))


def _parse_layers(layers: str) -> tuple[str, int, tuple[str, ...]]:
    """``(kind, K, names)``: kind is last/first/random (with K), ``all`` or ``names``."""
    text = layers.strip()
    if text == "all":
        return "all", 0, ()
    if ":" in text:
        selector, plus_head = text.removesuffix("+head"), text.endswith("+head")
        kind, _, count = selector.partition(":")
        if kind.strip() not in _SELECTORS:
            raise ValueError(f"layers={layers!r}: unknown selector {kind.strip()!r}; {_LAYERS_HELP}")
        bad_k = f"layers={layers!r}: K must be a positive integer"
        if (k := _as_int(count, bad_k)) < 1:
            raise ValueError(bad_k)
        return kind.strip(), k, ("head",) if plus_head else ()
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise ValueError(f"layers={layers!r}: {_LAYERS_HELP}")
    return "names", 0, names


def _parse_members(members: str) -> tuple[str, int, tuple[int, ...]]:
    """``(kind, K, indices)``: kind is ``all``, ``count`` (with K) or ``indices``."""
    msg = f"members={members!r}: use 'all', a count of members, or indices like '0,3,5'"
    if members.strip() == "all":
        return "all", 0, ()
    if "," not in members:
        count = _as_int(members, msg)
        if count < 1:
            raise ValueError(f"members={members!r}: the count must be >= 1 (alpha=0 is the no-op)")
        return "count", count, ()
    idx = tuple(_as_int(p, msg) for p in members.split(",") if p.strip())
    if not idx or min(idx) < 0 or len(set(idx)) != len(idx):
        raise ValueError(f"members={members!r}: indices must be distinct, >= 0, and at least one")
    return "indices", 0, idx


@dataclass(frozen=True)
class ResetSpec:
    """What :func:`reset_` resets, and how; also the ``reset.*`` config of MBPO (``mbpo/config.py``).

    Args:
        layers: ``last:K`` / ``first:K`` (the K hidden layers nearest the output / input),
            ``random:K`` (K distinct hidden layers drawn with the generator), each with ``+head`` for the
            output layer too (``last:1+head``: the paper's code's model reset), ``all`` (every
            layer, the head included: a whole fresh network), or module names as a list or a
            comma-separated string (``"hidden.0,head"``, resolved with ``get_submodule``; a
            name that holds several layers stands for all of them).
        members: ``"all"``, a count K (K distinct members drawn with the generator; ``3`` or
            ``"3"``), or explicit indices (``[0, 3, 5]`` or ``"0,3,5"``; ``"3,"`` is index 3).
        alpha: new = (1 − alpha)·old + alpha·fresh, in [0, 1]: 1 is a hard reset, 0 a no-op.
        optimizer: ``"auto"`` (default) a new optimizer state for the reset weights: ``"fresh"``
            where whole tensors are reset, ``"reset"`` where only some members are; ``"reset"``
            zeroes the optimizer moments of exactly the reset entries, ``"keep"`` leaves them,
            ``"fresh"`` also restarts the step counters of fully reset tensors (see the module
            docstring for where the default comes from and the step-counter effect of ``reset``).
        init: ``"own"`` (default) fresh values from each layer's own initialiser, ``"torch_default"`` from
            PyTorch's default of its type (linear layers: weight and bias ~ U(±1/sqrt(fan_in)), what the
            paper's code's ``reset_parameters()`` draws).

    Lists and counts are stored in their string forms (``[0, 3]`` → ``"0,3"``), so a spec is
    hashable and reads the same in code, YAML and on the command line.

    Raises:
        ValueError: on bad syntax or ranges; :meth:`check` adds the model's sizes.
    """

    layers: str = setting("last:2", "layers: last:K | first:K | random:K (hidden layers; +head: and the output "
                                    "layer) | all | names (a,b)")
    members: str = setting("all", "members: all | a count (drawn with the seed) | indices like 0,3,5")
    alpha: float = setting(1.0, "1 = hard reset, 0 = no-op, in between new=(1-a)*old+a*fresh (DreamerV2: 0.8)")
    optimizer: OptimizerReset = setting(
        OptimizerReset.auto, "optimizer state of reset weights: auto (fresh where whole tensors are reset, else "
                             "reset) | fresh (new state) | reset (moments zeroed, step count kept) | keep")
    init: ResetInit = setting(ResetInit.own, "fresh values: own (the layer's initialiser) | torch_default "
                                             "(PyTorch's default, U(+-1/sqrt(fan_in)): the paper's code)")

    def __post_init__(self) -> None:
        object.__setattr__(self, "layers", _normalise_layers(self.layers))
        object.__setattr__(self, "members", _normalise_members(self.members))
        _ = self.parsed_layers, self.parsed_members  # parsed once, here: bad syntax raises now
        a = self.alpha
        if isinstance(a, bool) or not isinstance(a, int | float) or not 0.0 <= a <= 1.0:
            raise ValueError(f"alpha must be in [0, 1], got {a!r}")
        object.__setattr__(self, "alpha", float(a))
        try:
            object.__setattr__(self, "optimizer", OptimizerReset(self.optimizer))
        except ValueError:
            raise ValueError(f"optimizer must be 'auto', 'reset', 'keep' or 'fresh', got {self.optimizer!r}") from None
        try:
            object.__setattr__(self, "init", ResetInit(self.init))
        except ValueError:
            raise ValueError(f"init must be 'own' or 'torch_default', got {self.init!r}") from None
        if self.optimizer is OptimizerReset.fresh and self.parsed_members[0] != "all":
            raise ValueError(f"optimizer=fresh restarts whole tensors, but members={self.members} resets only "
                             "some members of each; use optimizer=reset")

    @cached_property
    def parsed_layers(self) -> tuple[str, int, tuple[str, ...]]:
        """``(kind, K, names)``: kind is last/first/random (with K), ``all`` or ``names``."""
        return _parse_layers(self.layers)

    @cached_property
    def parsed_members(self) -> tuple[str, int, tuple[int, ...]]:
        """``(kind, K, indices)``: kind is ``all``, ``count`` (with K) or ``indices``."""
        return _parse_members(self.members)

    def check(self, num_layers: int, num_members: int) -> None:
        """Raise ``ValueError`` if the spec asks for more layers or members than the model has.

        Args:
            num_layers: hidden layers the model has (what ``last:K`` and friends count).
            num_members: ensemble members ``M``.
        """
        self._check_layers(num_layers, "hidden layers")
        self._check_members(num_members)

    def _check_layers(self, n: int, noun: str) -> None:
        kind, k, _ = self.parsed_layers
        if kind in _SELECTORS and k > n:
            raise ValueError(f"layers={self.layers} asks for {k} layers but the model has {n} {noun}")

    def _check_members(self, m: int) -> None:
        kind, k, idx = self.parsed_members
        text = self.members.rstrip(",")
        if kind == "count" and k > m:
            raise ValueError(f"members={text} asks for {k} members but the model has {m}")
        if kind == "indices" and max(idx) >= m:
            raise ValueError(f"members={text} names member {max(idx)} but the model has {m} members (0-{m - 1})")


def _ranges(xs: tuple[int, ...]) -> str:
    """``(0, 1, 2, 5)`` → ``"0-2,5"``."""
    runs: list[list[int]] = []
    for x in xs:
        if runs and x == runs[-1][1] + 1:
            runs[-1][1] = x
        else:
            runs.append([x, x])
    return ",".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)


@dataclass(frozen=True)
class ResetReport:
    """What one :func:`reset_` call did.

    Args:
        layers: names of the reset layers, in the order their fresh values were drawn.
        members: reset member indices (empty for layers without a member axis).
        alpha: the blend weight applied.
        optimizer_reset: whether the optimizer state of the reset entries was reset.
        numel: number of parameter entries written (0 when alpha = 0).
        fresh: the whole optimizer state of the reset tensors was dropped (``optimizer="fresh"``).
    """

    layers: tuple[str, ...]
    members: tuple[int, ...]
    alpha: float
    optimizer_reset: bool
    numel: int
    fresh: bool = False

    def describe(self) -> str:
        """One line for logs."""
        target = ",".join(self.layers) + (f" of members {_ranges(self.members)}" if self.members else "")
        if self.numel == 0:
            return f"reset nothing: {target} with alpha={self.alpha}"
        moments = ("optimizer state restarted" if self.fresh else "optimizer moments zeroed") if self.optimizer_reset \
            else "optimizer moments untouched"
        return f"reset {target} (alpha={self.alpha}, {moments}, {self.numel} entries)"


def _own_params(m: nn.Module) -> bool:
    return next(m.parameters(recurse=False), None) is not None


def _all_layers(module: nn.Module) -> list[tuple[str, nn.Module]]:
    """Every module with parameters of its own, in registration order; one without an
    initialiser raises (a reset never skips a layer silently)."""
    found = [(n, m) for n, m in module.named_modules() if _own_params(m)]
    for n, m in found:
        if not has_initialiser(m):
            raise ValueError(f"layers: {n or type(module).__name__!r} is a {type(m).__name__} with parameters "
                             "and no initialiser; give it sample_init(generator) or use set_initialiser")
    return found


def _randperm(n: int, generator: torch.Generator | None) -> torch.Tensor:
    return torch.randperm(n, generator=generator, device=generator.device if generator is not None else "cpu")


def _by_name(module: nn.Module, names: tuple[str, ...]) -> list[tuple[str, nn.Module]]:
    out: list[tuple[str, nn.Module]] = []
    for name in names:
        try:
            sub = module.get_submodule(name)
        except AttributeError:
            raise ValueError(f"layers: {type(module).__name__} has no submodule {name!r}") from None
        found = [(f"{name}.{n}" if n else name, m) for n, m in _all_layers(sub)]
        if not found:
            raise ValueError(f"layers: {name!r} holds no layer with parameters")
        out += [(n, m) for n, m in found if all(m is not seen for _, seen in out)]
    return out


def _choose_layers(module: nn.Module, spec: ResetSpec, g: torch.Generator | None) -> list[tuple[str, nn.Module]]:
    kind, k, names = spec.parsed_layers
    if kind in ("all", "names"):
        found = _all_layers(module) if kind == "all" else _by_name(module, names)
        if not found:
            raise ValueError(f"layers=all: {type(module).__name__} has no layer with parameters")
        return found
    listed = callable(getattr(module, "reset_layers", None))
    pool = list(module.reset_layers()) if listed else _all_layers(module)
    spec._check_layers(len(pool), "hidden layers" if listed else "linear layers")
    if kind == "first":
        chosen = pool[:k]
    elif kind == "last":
        chosen = pool[-k:]
    else:
        chosen = [pool[i] for i in sorted(_randperm(len(pool), g)[:k].tolist())]
    return chosen + [layer for layer in _by_name(module, _heads(module, names)) if layer not in chosen]


def _heads(module: nn.Module, names: tuple[str, ...]) -> tuple[str, ...]:
    """``names`` of a selector's ``+head`` (``("head",)``) as the path of ``module``'s one submodule named ``head``."""
    if not names:
        return ()
    found = [n for n, _ in module.named_modules() if n == "head" or n.endswith(".head")]
    if len(found) != 1:
        raise ValueError(f"layers=...+head: {type(module).__name__} needs exactly one submodule named 'head', "
                         f"found {found or 'none'}")
    return (found[0],)


def _choose_members(spec: ResetSpec, layers: list[tuple[str, nn.Module]], g: torch.Generator | None,
                    block: tuple[int, int] | None = None) -> tuple[int, ...]:
    kind, k, idx = spec.parsed_members
    sizes = {m.members if block is None else block[1] for _, m in layers if isinstance(m, EnsembleLinear)}
    if kind == "all":
        return tuple(range(next(iter(sizes)))) if len(sizes) == 1 else ()
    plain = [n for n, m in layers if not isinstance(m, EnsembleLinear)]
    if plain:
        raise ValueError(f"members={spec.members!r} needs a member axis but {plain[0]!r} has none (use all)")
    if len(sizes) != 1:
        raise ValueError(f"members={spec.members!r}: the chosen layers have different member counts {sorted(sizes)}")
    n = sizes.pop()
    spec._check_members(n)
    chosen = idx if kind == "indices" else _randperm(n, g)[:k].tolist()
    return tuple(sorted(chosen))


def _blend_(p: torch.Tensor, fresh: torch.Tensor, rows: torch.Tensor | None, alpha: float,
            fresh_rows: torch.Tensor | None = None) -> int:
    """Blend rows ``rows`` of ``p`` (all: ``None``) toward rows ``fresh_rows`` of ``fresh`` (default: the same)."""
    pick = rows if fresh_rows is None else fresh_rows
    new = fresh if pick is None else fresh.index_select(0, pick)
    if alpha < 1.0:  # alpha = 1 copies, so a hard reset also clears non-finite weights
        new = torch.lerp(p if rows is None else p.index_select(0, rows), new, alpha)
    if rows is None:
        p.copy_(new)
    else:
        p.index_copy_(0, rows, new)
    return new.numel()


def _zero_moments_(state: dict, rows: torch.Tensor | None) -> None:
    for key in _MOMENTS:
        t = state.get(key)
        if not isinstance(t, torch.Tensor) or t.dim() == 0:
            continue
        if rows is None:
            t.zero_()
        else:
            t.index_fill_(0, rows.to(t.device), 0)


def _fresh(layer: nn.Module, init: ResetInit, generator: torch.Generator | None, count: int | None
           ) -> dict[str, torch.Tensor]:
    """Fresh values of ``layer``'s parameters (for ``count`` members of one seed's block) from ``init``."""
    if isinstance(layer, EnsembleLinear):
        return layer.sample_init(generator, count, uniform=init is ResetInit.torch_default)
    return fresh_parameters(layer, generator, torch_default=init is ResetInit.torch_default)


@torch.no_grad()
def reset_(
    module: nn.Module,
    spec: ResetSpec,
    generator: torch.Generator | None = None,
    optimizer: torch.optim.Optimizer | None = None,
    block: tuple[int, int] | None = None,
) -> ResetReport:
    """Reset part of ``module`` in place: the paper's world model resetting, general form.

    Implements "Reset the world model" of Algorithm 1 (Sec. "Reset the world model instead of
    the agent"; MBPO: ``ResetSpec("last:2")`` on all members). With ``alpha < 1`` it is the EMA
    reset φ ← (1 − α)·φ + α·φ_random the paper uses for DreamerV2 with α = 0.8 (Sec. "Overall
    performance of model reset"). The layer pool of ``last``/``first``/``random`` is
    ``module.reset_layers()`` when the module has it, else every layer in registration
    order; ``all`` and names look at every layer. Fresh values come from each layer's own
    initialiser (``nn/init.py``). The generator is drawn from in this order: layers
    (``random:K``), members (a count), then each reset layer's full-shape init, so one seed
    gives one reset on any device.

    Not touched: layers outside the target, the head unless named or ``all``, members that are
    not selected, buffers (e.g. input scalers), and, unless the state is restarted (``"fresh"``,
    or ``"auto"`` on whole tensors), the optimizer's step counters.

    Args:
        module: the network, e.g. an ``EnsembleMLP`` (weights ``[M, in, out]``).
        spec: what to reset.
        generator: source of the random choices and fresh values (None: the global RNG).
        optimizer: whose moments (``exp_avg``, ``exp_avg_sq``, ``max_exp_avg_sq``) of exactly
            the reset entries are zeroed when ``spec.optimizer == "reset"`` (or ``"auto"`` on part of
            a tensor), or whose whole state of the reset tensors is dropped when ``"fresh"`` (or
            ``"auto"`` on whole tensors) (where only rows of a tensor are reset,
            an optimizer with ``restart(param, rows)``, e.g. :class:`~primacy.nn.seed_adam.SeedAdam`,
            restarts exactly those rows).
        block: ``(first, count)``: reset one seed of a seed-axis network, whose members are rows
            ``first … first + count − 1`` of every member axis. ``members`` counts within the block,
            the fresh values are drawn for ``count`` members (as that seed's own network would draw
            them) and the report names members within the block.

    Returns:
        A :class:`ResetReport`. With ``alpha = 0`` nothing is written (``numel == 0``).

    Raises:
        ValueError: if the spec asks for layers or members the module lacks; nothing is written.
    """
    layers = _choose_layers(module, spec, generator)
    members = _choose_members(spec, layers, generator, block)
    names = tuple(n for n, _ in layers)
    if spec.alpha == 0.0:
        return ResetReport(names, members, 0.0, False, 0)
    if block is not None and any(not isinstance(m, EnsembleLinear) for _, m in layers):
        raise ValueError("a reset of one seed's block needs layers with a member axis")
    mode = spec.optimizer if optimizer is not None else OptimizerReset.keep
    numel, any_fresh = 0, False
    for name, layer in layers:
        ensemble = isinstance(layer, EnsembleLinear)
        first, count = block if block is not None and ensemble else (0, getattr(layer, "members", 0))
        chosen = members or tuple(range(count))
        full = not ensemble or (first == 0 and len(chosen) == layer.members)
        whole = not ensemble or len(chosen) == count  # the whole tensor, or one seed's whole block of it
        layer_mode = (OptimizerReset.fresh if whole else OptimizerReset.reset) if mode is OptimizerReset.auto \
            else mode
        any_fresh |= layer_mode is OptimizerReset.fresh
        device = layer.weight.device if ensemble else None
        rows = None if full else torch.tensor([first + m for m in chosen], device=device)
        fresh_rows = None if full or block is None else torch.tensor(chosen, device=device)
        restart = getattr(optimizer, "restart", None)
        if layer_mode is OptimizerReset.fresh and not full and restart is None:
            raise ValueError(f"optimizer=fresh: {name} is only partly reset (members {members}); use optimizer=reset")
        fresh_values = _fresh(layer, spec.init, generator, None if block is None else count)
        for pname, fresh in fresh_values.items():
            p = getattr(layer, pname)
            numel += _blend_(p, fresh, rows, spec.alpha, fresh_rows)
            if layer_mode is OptimizerReset.reset:
                _zero_moments_(optimizer.state.get(p, {}), rows)
            elif layer_mode is OptimizerReset.fresh and full:
                optimizer.state.pop(p, None)
            elif layer_mode is OptimizerReset.fresh:
                restart(p, rows)
    return ResetReport(names, members, spec.alpha, mode is not OptimizerReset.keep, numel, fresh=any_fresh)
