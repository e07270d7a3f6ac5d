import numpy as np
import pytest
import torch

from primacy.data.sequence import SequenceReplay, SequenceReplayConfig, step_spec

SPEC = step_spec((1, 4, 4), np.uint8, 2)


def _step(t: int) -> dict:
    return {"obs": np.full((1, 4, 4), t % 256, np.uint8), "action": np.array([t, -t], np.float32),
            "reward": float(t), "is_first": float(t % 7 == 0), "is_terminal": 0.0}


def _filled(folder, steps: int, **cfg) -> SequenceReplay:
    replay = SequenceReplay(folder, SPEC, SequenceReplayConfig(**{"chunk": 5, **cfg}))
    for t in range(steps):
        replay.add(_step(t))
    return replay


def test_sequences_are_consecutive_steps_across_chunks(tmp_path):
    replay = _filled(tmp_path, 23)
    assert (replay.done, replay.fill, len(replay)) == (4, 3, 23)
    assert sorted(p.name for p in tmp_path.iterdir())[:2] == ["0000000.action.npy", "0000000.is_first.npy"]
    batch = replay.sample(64, 6, torch.Generator().manual_seed(0))
    assert batch["obs"].shape == (64, 6, 1, 4, 4) and batch["obs"].dtype == np.uint8
    starts = batch["reward"][:, 0]
    assert np.array_equal(batch["reward"], starts[:, None] + np.arange(6))  # consecutive, chunks crossed
    assert np.array_equal(batch["action"][..., 1], -batch["reward"])
    assert np.array_equal(batch["obs"][:, :, 0, 0, 0], batch["reward"].astype(np.uint8))
    assert starts.min() >= 0 and starts.max() <= 17 and len(set(starts.tolist())) > 10


def test_finished_chunks_are_memory_mapped_files(tmp_path):
    replay = _filled(tmp_path, 12)
    assert isinstance(replay._finished[0]["obs"], np.memmap)
    assert np.load(tmp_path / "0000001.reward.npy").tolist() == [5, 6, 7, 8, 9]


def test_capacity_drops_oldest_chunks_and_prune_deletes_their_files(tmp_path):
    replay = _filled(tmp_path, 32, capacity=10)  # 2 chunks kept + open
    assert (replay.first, replay.done, len(replay)) == (4, 6, 12)
    batch = replay.sample(100, 3, torch.Generator().manual_seed(1))
    assert batch["reward"].min() >= 20
    assert (tmp_path / "0000000.obs.npy").exists()  # kept until a checkpoint stops referring to it
    replay.prune()
    assert not (tmp_path / "0000003.obs.npy").exists() and (tmp_path / "0000004.obs.npy").exists()


def test_resume_restores_the_open_chunk_and_deletes_later_chunks(tmp_path):
    replay = _filled(tmp_path, 13)
    state = replay.state_dict()
    for t in range(13, 27):  # the run goes on and writes chunks 2..4 before it crashes
        replay.add(_step(t))
    assert (tmp_path / "0000004.obs.npy").exists()
    resumed = SequenceReplay(tmp_path, SPEC, SequenceReplayConfig(chunk=5))
    resumed.load_state_dict(state)
    assert not (tmp_path / "0000002.obs.npy").exists()
    for t in range(13, 27):
        resumed.add(_step(t))
    g1, g2 = torch.Generator().manual_seed(3), torch.Generator().manual_seed(3)
    a, b = replay.sample(20, 4, g1), resumed.sample(20, 4, g2)
    assert all(np.array_equal(a[k], b[k]) for k in SPEC)


def test_resume_refuses_missing_chunks_and_another_chunk_size(tmp_path):
    replay = _filled(tmp_path, 13)
    state = replay.state_dict()
    with pytest.raises(ValueError, match="chunks of 5"):
        SequenceReplay(tmp_path, SPEC, SequenceReplayConfig(chunk=4)).load_state_dict(dict(state))
    (tmp_path / "0000001.obs.npy").unlink()
    with pytest.raises(ValueError, match="missing"):
        SequenceReplay(tmp_path, SPEC, SequenceReplayConfig(chunk=5)).load_state_dict(state)


def test_sampling_needs_one_full_sequence(tmp_path):
    replay = _filled(tmp_path, 3)
    with pytest.raises(ValueError, match="fewer than one sequence"):
        replay.sample(1, 4, torch.Generator())
